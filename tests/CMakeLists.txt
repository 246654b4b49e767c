pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# One ctest entry per suite (named after it, or NAME); each runs in its own
# process with a timeout (four times longer under the sanitizers: the end of
# this file).
function(idm_test name)
  cmake_parse_arguments(T "" "NAME" "" ${ARGN})
  if(NOT T_NAME)
    set(T_NAME ${name})
  endif()
  add_executable(${name} ${name}.c ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE impactdem PkgConfig::CMOCKA)
  add_test(NAME ${T_NAME} COMMAND ${name})
  # ctest -j2 runs two suites at once on two cores: one OpenMP thread each
  # unless a test asks for more (spinning barriers collapse when oversubscribed)
  set_tests_properties(${T_NAME} PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endfunction()

idm_test(test_contact_law)
idm_test(test_statics)
idm_test(test_neighbour)
idm_test(test_determinism)
idm_test(test_balance)
idm_test(test_fused)
idm_test(test_roots)
# every instance of the force kernel the CPU runs, against the scalar one, bit for bit
idm_test(test_kernels_agree NAME kernels_agree)
idm_test(test_params)
# friction and rotation against rigid-body theory, inclines and a colliding cloud
idm_test(test_friction)
idm_test(test_impact)
idm_test(test_prepare)
idm_test(test_model)
idm_test(test_fit)
idm_test(test_trajectory_fit)
idm_test(test_analyze)
idm_test(test_paper_protocol)
idm_test(test_bed_file)
# tests/data/bed_v1.h5: a 20-grain bed of format version 1 (unsealed), as the
# program wrote it before bed files were sealed
target_compile_definitions(test_bed_file PRIVATE IDM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
idm_test(test_export)
idm_test(test_import)
idm_test(test_movie)
# the test decodes the movies with libavformat itself: linked here, not in the library
target_link_libraries(test_movie PRIVATE PkgConfig::LIBAV PkgConfig::CAIRO)
idm_test(test_refusals)
idm_test(test_sweep_plan)

add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:impactdem_cli>)
# plan: the experiment of issue 33 by hand, and its refusals
add_test(NAME cli_plan COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan.sh $<TARGET_FILE:impactdem_cli>)
# impact --bed auto: the bed by the sweep's rules, cached; zt.png; the experiment's options
add_test(NAME cli_bed_auto COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_bed_auto.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(cli_bed_auto PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1")
# docs/parameters.md has a row for every key `config` prints, and no other
add_test(NAME docs_parameters COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_parameters.sh $<TARGET_FILE:impactdem_cli>
         ${PROJECT_SOURCE_DIR}/docs/parameters.md)
set_tests_properties(cli_errors PROPERTIES TIMEOUT 120)
# Command-line refusals: bad arguments and unwritable outputs exit 2, named, nothing written.
add_test(NAME bench_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(bench_smoke PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# the include graph of src/: no upward arrow between the layers, no cycle
# between the files of a folder (tools/include_graph.sh, docs/extending.md)
add_test(NAME include_graph COMMAND bash ${PROJECT_SOURCE_DIR}/tools/include_graph.sh ${PROJECT_SOURCE_DIR}/src)

# no tracked file over 1 MB, no beds, series, checkpoints or movies in git
add_test(NAME repository_files COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repository_files.sh ${PROJECT_SOURCE_DIR})

# cmake --install into a temporary prefix, then examples/drop built out of
# tree with find_package(impactdem) and with pkg-config, and run; not under
# the sanitizers or the fuzzers (an instrumented library needs their flags)
if(NOT IDM_SANITIZE AND NOT IDM_FUZZ)
  add_test(NAME install_example COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_example.sh ${PROJECT_BINARY_DIR}
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_example PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
endif()

# the source commit that builds record (cmake/source_commit.cmake)
add_test(NAME source_commit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/source_commit.sh ${PROJECT_SOURCE_DIR}
         $<TARGET_FILE:impactdem_cli>)
set_tests_properties(source_commit PROPERTIES TIMEOUT 60)

# fit --simulate on a tiny case: a bed of ~1000 grains and one impact (about 15 s)
add_test(NAME fit_simulate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fit_simulate.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(fit_simulate PROPERTIES TIMEOUT 1200 LABELS slow ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
# movie and import at the command line (tests/movie_import_cli.sh)
add_test(NAME movie_import_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/movie_import_cli.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(movie_import_cli PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# mu = 0: the frictionless engine's series.csv, bit for bit (tests/friction_md5.sh)
add_test(NAME friction_md5 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/friction_md5.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(friction_md5 PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

add_test(NAME cli_refusals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_refusals.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(cli_refusals PROPERTIES TIMEOUT 300)

# Sweeps (tests/sweep/): restart semantics and failures, command-line errors,
# reproduce --scale tiny end to end, and MPI against a local sweep.
add_test(NAME sweep_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/cli.sh $<TARGET_FILE:impactdem_cli>)
add_test(NAME sweep_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/restart.sh $<TARGET_FILE:impactdem_cli>)
add_test(NAME sweep_order COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/order.sh $<TARGET_FILE:impactdem_cli>)
add_test(NAME reproduce_tiny COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/reproduce_tiny.sh $<TARGET_FILE:impactdem_cli>)
add_test(NAME reproduce_friction_tiny COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/reproduce_friction_tiny.sh $<TARGET_FILE:impactdem_cli>)
# part 4 of the committed friction campaign's report, recomputed from its printed laws and eq. (4.2)
add_test(NAME friction_report_part4 COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/friction_report_part4.sh $<TARGET_FILE:impactdem_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(friction_report_part4 PROPERTIES TIMEOUT 600)
# a bed from prepare: named by a plan, or copied into beds/; refused alike by the dry run and the run
add_test(NAME sweep_named_bed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/named_bed.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(sweep_cli sweep_named_bed PROPERTIES TIMEOUT 180)
# generous: under the sanitizers (Debug, -O0) reproduce_tiny takes ~10 min on 2 shared cores
set_tests_properties(sweep_restart sweep_order reproduce_tiny reproduce_friction_tiny PROPERTIES TIMEOUT 1800 LABELS slow)
# SIGKILL a real sweep at random moments (fixed seed); results equal an uninterrupted sweep
add_test(NAME sweep_kill COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/kill.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(sweep_kill PROPERTIES TIMEOUT 600 LABELS slow)
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME sweep_mpi COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/mpi.sh $<TARGET_FILE:impactdem_cli>
           ${MPIEXEC_EXECUTABLE})
  # Open MPI's own allocations outlive MPI_Finalize: no leak report under the sanitizers
  set_tests_properties(sweep_mpi PROPERTIES TIMEOUT 1800 LABELS slow ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
# Random bad arguments and random damage to every kind of input file (fixed
# seed): each refused with 2 and nothing changed, or accepted with the
# undamaged input's result.
# (fewer cases under the sanitizers, where each command costs ~5x: the CI's time)
if(IDM_SANITIZE)
  set(IDM_PROPERTY_CASES 8)
else()
  set(IDM_PROPERTY_CASES 20)
endif()
add_test(NAME property_refusals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/property_refusals.sh $<TARGET_FILE:impactdem_cli>
         28 ${IDM_PROPERTY_CASES})
set_tests_properties(property_refusals PROPERTIES TIMEOUT 600)

# The sanitizers make the engine 5-10 times slower: test_impact, test_prepare
# and cli_bed_auto ran past 300 s under ASan+UBSan on the loaded 2-core host.
# A timeout guards against a hang; it measures the host, not the code.
if(IDM_SANITIZE)
  get_property(idm_all_tests DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS idm_all_tests)
    get_test_property(${t} TIMEOUT idm_timeout)
    if(idm_timeout)
      math(EXPR idm_timeout "${idm_timeout} * 4")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${idm_timeout})
    endif()
  endforeach()
endif()
