# The look stage: umbra-tonemap and its library. OpenColorIO and OpenImageIO are C++ only, so
# this directory enables C++ for its one bridge file (bridge.cpp); the renderer never links them.
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# pkg-config imported targets: Debian 12's CMake configs of both packages are broken (notes).
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

file(GLOB UMBRA_TONEMAP_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(umbra_tonemap STATIC ${UMBRA_TONEMAP_SRC} bridge.cpp)
target_include_directories(umbra_tonemap PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(umbra_tonemap PUBLIC umbra_io umbra_aov m
                      PRIVATE PkgConfig::OCIO PkgConfig::OIIO)

include(GNUInstallDirs)
add_executable(umbra-tonemap ${PROJECT_SOURCE_DIR}/src/cli/umbra_tonemap.c)
target_link_libraries(umbra-tonemap PRIVATE umbra_tonemap)
target_include_directories(umbra-tonemap PRIVATE ${CMAKE_BINARY_DIR}/generated)
# Beside umbra-render: build/umbra-tonemap.
set_target_properties(umbra-tonemap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# The default config: the source tree's when run from a build, else the installed copy, looked
# up relative to the program so that `cmake --install --prefix` anywhere works.
file(RELATIVE_PATH UMBRA_BIN_TO_DATA ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR})
target_compile_definitions(umbra-tonemap PRIVATE
  UMBRA_OCIO_SOURCE="${PROJECT_SOURCE_DIR}/ocio/config.ocio"
  UMBRA_OCIO_INSTALLED="${UMBRA_BIN_TO_DATA}/umbra/ocio/config.ocio")
install(FILES ${PROJECT_SOURCE_DIR}/ocio/config.ocio DESTINATION ${CMAKE_INSTALL_DATADIR}/umbra/ocio)

# Its unit tests live in tests/ but are built here: a target that links C++ code must sit in a
# directory where C++ is enabled (enable_language applies to this directory and below).
add_executable(tonemap_units ${PROJECT_SOURCE_DIR}/tests/tonemap_units.c)
target_link_libraries(tonemap_units PRIVATE umbra_tonemap)
target_compile_definitions(tonemap_units PRIVATE UMBRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME tonemap_units COMMAND tonemap_units)
set_tests_properties(tonemap_units PROPERTIES LABELS unit)
