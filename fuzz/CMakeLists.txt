# libFuzzer harnesses (IDM_FUZZ=ON, clang only): the library is built with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt),
# each harness links libFuzzer's main. Run them with fuzz/run_all.sh.
set(IDM_FUZZERS fuzz_params fuzz_bed_load fuzz_checkpoint_load fuzz_summary fuzz_import)
foreach(f IN LISTS IDM_FUZZERS)
  add_executable(${f} ${f}.c)
  target_include_directories(${f} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${f} PRIVATE -fsanitize=fuzzer)
  target_link_options(${f} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${f} PRIVATE impactdem)
endforeach()

# Regenerates the binary seeds under fuzz/corpus/ (not run by the build).
add_executable(make_corpus make_corpus.c)
target_include_directories(make_corpus PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(make_corpus PRIVATE impactdem)

add_custom_target(fuzzers DEPENDS ${IDM_FUZZERS} make_corpus)
