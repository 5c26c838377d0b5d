# Every tests/test_*.c is one unit-test executable and one CTest test of the same name.
file(GLOB UMBRA_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${UMBRA_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE umbra_core)
  target_compile_definitions(${name} PRIVATE
    UMBRA_SOURCE_DIR="${CMAKE_SOURCE_DIR}" UMBRA_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS unit)
endforeach()
set_tests_properties(test_extreme PROPERTIES LABELS extreme)
set_tests_properties(test_validate PROPERTIES LABELS validation)

# End-to-end tests: scripts that run umbra-render and read its output back.
file(GLOB UMBRA_E2E_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e_*.sh)
foreach(src ${UMBRA_E2E_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${src})
  set_tests_properties(${name} PROPERTIES LABELS e2e ENVIRONMENT
    "UMBRA_RENDER=$<TARGET_FILE:umbra-render>;UMBRA_SOURCE_DIR=${CMAKE_SOURCE_DIR};UMBRA_EXRCHECK=$<TARGET_FILE:umbra-exrcheck>;UMBRA_TONEMAP=$<TARGET_FILE:umbra-tonemap>;UMBRA_PLATE=$<TARGET_FILE:umbra-plate>;UMBRA_TMP=${CMAKE_BINARY_DIR}/e2e-tmp")
endforeach()

# A small reader used by the end-to-end scripts: prints channels, attributes and pixel values.
add_executable(umbra-exrcheck exrcheck.c)
target_link_libraries(umbra-exrcheck PRIVATE umbra_io m)
set_tests_properties(test_kerr test_kerr_render PROPERTIES LABELS "kerr;extreme")
set_tests_properties(test_elliptic test_kerr_exact PROPERTIES LABELS "kerr;unit")
