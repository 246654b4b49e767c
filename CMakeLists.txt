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

add_library(impactdem STATIC
  src/core/status.c
  src/core/params.c
  src/core/ini_file.c
  src/core/neighbour.c
  src/core/history.c
  src/core/forces.c
  src/core/forces_scalar.c
  src/core/world.c
  src/core/collide.c
  src/core/bed.c
  src/analysis/kd_ode.c
  src/analysis/model.c
  src/analysis/fit.c
  src/analysis/trajectory_fit.c
  src/analysis/runs.c
  src/analysis/analyze.c
  src/analysis/analyze_report.c
  src/analysis/paper_protocol.c
  src/run/prepare.c
  src/run/impact.c
  src/run/run_folder.c
  src/run/sweep_plan.c
  src/run/sweep.c
  src/io/checkpoint.c
  src/io/file_util.c
  src/io/bed_file.c
  src/io/sealed_file.c
  src/io/export.c
  src/io/trajectory_csv.c
  src/io/render.c
  src/io/disks.c
  src/io/frames.c
  src/io/movie.c
  src/io/import.c
  src/run/snapshots.c
  ${IDM_COMMIT_C}
)
add_dependencies(impactdem idm_source_commit)
# The force kernel's vector instances (src/core/force_kernel.h), each built
# for its instruction set whatever the target and chosen at run time by the
# CPU (src/core/forces.c); the scalar one is always built. The AVX2 one is
# kept to AVX2 under -march=native too, so that it is what an AVX2 CPU runs.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64|i.86")
  target_sources(impactdem PRIVATE src/core/forces_avx2.c src/core/forces_avx512.c)
  set_source_files_properties(src/core/forces_avx2.c PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-mno-avx512f")
  set_source_files_properties(src/core/forces_avx512.c PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx2;-mfma")
  target_compile_definitions(impactdem PRIVATE IDM_KERNEL_AVX2=1 IDM_KERNEL_AVX512=1)
endif()
target_include_directories(impactdem PUBLIC include ${CMAKE_BINARY_DIR}/generated PRIVATE src)
target_include_directories(impactdem SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_include_directories(impactdem SYSTEM PRIVATE ${LIBAV_INCLUDE_DIRS})
target_link_libraries(impactdem PUBLIC PkgConfig::INIH PkgConfig::CJSON PkgConfig::CAIRO PkgConfig::GSL
                      PkgConfig::ZLIB ${CMAKE_DL_LIBS} ${HDF5_C_LIBRARIES}
                      OpenMP::OpenMP_C m)

add_executable(impactdem_cli
  src/cli/main.c
  src/cli/cli_common.c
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
)
set_target_properties(impactdem_cli PROPERTIES OUTPUT_NAME impactdem)
target_include_directories(impactdem_cli PRIVATE src)
target_link_libraries(impactdem_cli PRIVATE impactdem)
if(MPI_C_FOUND)
  target_compile_definitions(impactdem_cli PRIVATE IDM_HAVE_MPI=1)
  target_link_libraries(impactdem_cli PRIVATE MPI::MPI_C)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(IDM_FUZZ)
  add_subdirectory(fuzz)
endif()
