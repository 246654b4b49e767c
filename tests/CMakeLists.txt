pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# One ctest entry per suite; each runs in its own process with a timeout.
function(idm_test name)
  add_executable(${name} ${name}.c ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE impactdem PkgConfig::CMOCKA)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endfunction()

idm_test(test_contact_law)
idm_test(test_statics)
idm_test(test_neighbour)
idm_test(test_determinism)
idm_test(test_params)
idm_test(test_model)
idm_test(test_fit)

add_test(NAME cli_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:impactdem_cli>)
set_tests_properties(cli_errors PROPERTIES TIMEOUT 120)
