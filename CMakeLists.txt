cmake_minimum_required(VERSION 3.25)
project(impactdem VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

option(IDM_WERROR "Treat warnings as errors" OFF)
option(IDM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(IDM_NATIVE "Optimise for the build machine (-march=native)" ON)
option(IDM_WITH_MPI "Build the MPI sweep when MPI is found" ON)
option(IDM_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; see docs/reliability.md)" OFF)

add_compile_options(-Wall -Wextra -Wshadow -Wno-unknown-pragmas -fno-math-errno)
add_compile_definitions(_DEFAULT_SOURCE)
if(IDM_WERROR)
  add_compile_options(-Werror)
endif()
if(IDM_NATIVE AND NOT IDM_SANITIZE)
  add_compile_options(-march=native)
endif()
if(IDM_SANITIZE)
  # -O1: the sanitized suite runs several times faster than at -O0, with the same checks
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(IDM_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IDM_FUZZ=ON needs clang: configure with CC=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
# movies (src/io/movie.c): H.264 by libx264 inside Debian's libavcodec, MP4 by libavformat;
# their headers here, the libraries opened at the first movie (movie.c says why)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
find_package(HDF5 REQUIRED COMPONENTS C)
include(GNUInstallDirs)
find_package(OpenMP REQUIRED COMPONENTS C)
if(IDM_WITH_MPI)
  find_package(MPI COMPONENTS C)
endif()

configure_file(include/impactdem/version.h.in ${CMAKE_BINARY_DIR}/generated/impactdem/version.h @ONLY)
# the git commit of the sources, looked up at every build (outputs record it: docs/reliability.md)
set(IDM_COMMIT_C ${CMAKE_BINARY_DIR}/generated/source_commit.c)
add_custom_target(idm_source_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${IDM_COMMIT_C} -P ${CMAKE_SOURCE_DIR}/cmake/source_commit.cmake
  BYPRODUCTS ${IDM_COMMIT_C}
  COMMENT "Looking up the source commit")

# The library, split by what each part depends on, so that a program that
# embeds the engine links only libm, OpenMP and inih (docs/extending.md,
# "Layers"): impactdem_engine (src/core, src/util), impactdem_model (eq.
# (4.2), src/model: GSL), impactdem_io (src/io and src/run: files,
# pictures, movies, bed preparation, impacts, sweeps: HDF5, cairo, cJSON,
# zlib) and impactdem_analysis (src/analysis: GSL, cJSON); `impactdem`
# links all four. Installed as the CMake package `impactdem`
# (impactdem::engine ... impactdem::impactdem) and the pkg-config modules
# impactdem and impactdem-engine.
add_library(impactdem_engine STATIC
  src/core/status.c
  src/core/fail.c
  src/core/params.c
  src/core/ini_file.c
  src/core/input_file.c
  src/core/neighbour.c
  src/core/lone_groups.c
  src/core/balance.c
  src/core/history.c
  src/core/forces.c
  src/core/forces_scalar.c
  src/core/world.c
  src/core/world_hooks.c
  src/core/collide.c
  src/core/bed.c
  ${IDM_COMMIT_C}
)
add_dependencies(impactdem_engine idm_source_commit)
# The force kernel's vector instances (src/core/force_kernel.h), each built
# for its instruction set whatever the target and chosen at run time by the
# CPU (src/core/forces.c); the scalar one is always built. The AVX2 one is
# kept to AVX2 under -march=native too, so that it is what an AVX2 CPU runs.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64|i.86")
  target_sources(impactdem_engine PRIVATE src/core/forces_avx2.c src/core/forces_avx512.c)
  set_source_files_properties(src/core/forces_avx2.c PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-mno-avx512f")
  set_source_files_properties(src/core/forces_avx512.c PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx2;-mfma")
  target_compile_definitions(impactdem_engine PRIVATE IDM_KERNEL_AVX2=1 IDM_KERNEL_AVX512=1)
endif()
target_link_libraries(impactdem_engine PUBLIC PkgConfig::INIH OpenMP::OpenMP_C m)

add_library(impactdem_model STATIC
  src/model/kd_ode.c
  src/model/model.c
)
target_link_libraries(impactdem_model PUBLIC impactdem_engine PkgConfig::GSL)

add_library(impactdem_io STATIC
  src/io/file_util.c
  src/io/bed_file.c
  src/io/bed_file_write.c
  src/io/bed_file_read.c
  src/io/sealed_file.c
  src/io/export.c
  src/io/render.c
  src/io/disks.c
  src/io/frames.c
  src/io/movie.c
  src/io/import.c
  src/run/checkpoint.c
  src/run/run_folder.c
  src/run/prepare.c
  src/run/impact.c
  src/run/snapshots.c
  src/run/sweep_plan.c
  src/run/sweep_estimate.c
  src/run/sweep_dry_run.c
  src/run/sweep_run.c
  src/run/sweep_folder.c
  src/run/sweep_items.c
  src/run/sweep_progress.c
  src/run/sweep_report.c
)
# movies: libav's headers here, its libraries opened at the first movie (src/io/movie.c)
target_include_directories(impactdem_io SYSTEM PRIVATE ${LIBAV_INCLUDE_DIRS})
target_link_libraries(impactdem_io PUBLIC impactdem_engine impactdem_model HDF5::HDF5 PkgConfig::CJSON
                      PkgConfig::CAIRO PkgConfig::ZLIB ${CMAKE_DL_LIBS})

add_library(impactdem_analysis STATIC
  src/analysis/fit.c
  src/analysis/trajectory_fit.c
  src/analysis/trajectory_csv.c
  src/analysis/analysis_internal.c
  src/analysis/runs.c
  src/analysis/force_points.c
  src/analysis/analysis_run.c
  src/analysis/scaling.c
  src/analysis/force_decomposition.c
  src/analysis/depth_fit.c
  src/analysis/jackknife.c
  src/analysis/analysis_json.c
  src/analysis/analysis_print.c
  src/analysis/figure_files.c
  src/analysis/figures.c
  src/analysis/figures_forces.c
  src/analysis/paper_protocol.c
  src/analysis/report.c
  src/analysis/report_tables.c
  src/analysis/friction_report.c
  src/analysis/paper_compare.c
)
target_link_libraries(impactdem_analysis PUBLIC impactdem_io impactdem_model PkgConfig::GSL PkgConfig::CJSON)

add_library(impactdem INTERFACE)
target_link_libraries(impactdem INTERFACE impactdem_analysis impactdem_io impactdem_model impactdem_engine)

set(IDM_LIBRARIES impactdem_engine impactdem_model impactdem_io impactdem_analysis)
foreach(lib IN LISTS IDM_LIBRARIES)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                             $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated> $<INSTALL_INTERFACE:include>
                             PRIVATE src)
  string(REPLACE "impactdem_" "" short ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${short})
endforeach()
set_target_properties(impactdem PROPERTIES EXPORT_NAME impactdem)

add_executable(impactdem_cli
  src/cli/main.c
  src/cli/cli_common.c
  src/cli/cli_signals.c
  src/cli/cli_gnuplot.c
  src/cli/cli_data.c
  src/cli/cli_output.c
  src/cli/cmd_collide.c
  src/cli/cmd_config.c
  src/cli/cmd_model.c
  src/cli/cmd_plan.c
  src/cli/cli_experiment.c
  src/cli/cli_bed_auto.c
  src/cli/cli_plot.c
  src/cli/cmd_fit.c
  src/cli/cmd_analyze.c
  src/cli/cmd_prepare.c
  src/cli/cmd_impact.c
  src/cli/cmd_bench.c
  src/cli/cmd_demo.c
  src/cli/cli_bed.c
  src/cli/cmd_inspect.c
  src/cli/cmd_export.c
  src/cli/cmd_render.c
  src/cli/cmd_movie.c
  src/cli/cmd_import.c
  src/cli/cmd_sweep.c
  src/cli/cmd_reproduce.c
  src/cli/mpi_wrap.c
  src/cli/sweep_workers.c
)
set_target_properties(impactdem_cli PROPERTIES OUTPUT_NAME impactdem)
# the data files (share/impactdem: the reproduction's plans), found beside
# the installed program or, from the build folder, in the source tree
set_source_files_properties(src/cli/cli_data.c PROPERTIES COMPILE_DEFINITIONS
                            IDM_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/share/impactdem")
target_include_directories(impactdem_cli PRIVATE src)
target_link_libraries(impactdem_cli PRIVATE impactdem)
if(MPI_C_FOUND)
  target_compile_definitions(impactdem_cli PRIVATE IDM_HAVE_MPI=1)
  target_link_libraries(impactdem_cli PRIVATE MPI::MPI_C)
endif()

# Run steps of the workflow presets (CMakePresets.json): the demo, valgrind
# over the main commands, 60 s of each fuzzer (IDM_FUZZ_SECONDS)
add_custom_target(demo COMMAND impactdem_cli demo --out ${PROJECT_SOURCE_DIR}/impactdem-demo
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} USES_TERMINAL)
add_custom_target(valgrind_run COMMAND bash ${PROJECT_SOURCE_DIR}/tests/valgrind_impact.sh ${PROJECT_BINARY_DIR}
                  DEPENDS impactdem_cli USES_TERMINAL)

# Install: the program, the libraries, the public headers, the CMake package
# and the pkg-config modules (examples/drop builds against them; the
# install_example test does it out of tree).
install(TARGETS impactdem_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY share/impactdem DESTINATION ${CMAKE_INSTALL_DATADIR})
install(TARGETS ${IDM_LIBRARIES} impactdem EXPORT impactdemTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/impactdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${PROJECT_BINARY_DIR}/generated/impactdem/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/impactdem)
set(IDM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/impactdem)
install(EXPORT impactdemTargets NAMESPACE impactdem:: DESTINATION ${IDM_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/impactdemConfig.cmake.in ${PROJECT_BINARY_DIR}/impactdemConfig.cmake
                              INSTALL_DESTINATION ${IDM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/impactdemConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/impactdemConfig.cmake ${PROJECT_BINARY_DIR}/impactdemConfigVersion.cmake
        DESTINATION ${IDM_CMAKE_DIR})
# the libraries are static: their dependencies go in Libs and Requires; the
# prefix is the .pc file's own place, so an install may be moved
set(IDM_OPENMP_FLAGS ${OpenMP_C_FLAGS})
string(REGEX REPLACE "[^/]+" ".." IDM_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/impactdem.pc.in ${PROJECT_BINARY_DIR}/impactdem.pc @ONLY)
configure_file(cmake/impactdem-engine.pc.in ${PROJECT_BINARY_DIR}/impactdem-engine.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/impactdem.pc ${PROJECT_BINARY_DIR}/impactdem-engine.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(IDM_FUZZ)
  add_subdirectory(fuzz)
endif()
