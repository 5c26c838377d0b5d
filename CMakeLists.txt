cmake_minimum_required(VERSION 3.18)
project(umbra VERSION 0.1.0 LANGUAGES C)

# C11: OpenEXRCore's headers use anonymous unions (not valid C99).
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(OpenMP REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
# pkg-config imported targets sidestep the Debian 12 CMake-config packaging bugs.
pkg_check_modules(EXR REQUIRED IMPORTED_TARGET OpenEXR)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)

# Version string with the git commit, regenerated at every build (provenance in every EXR).
find_package(Git QUIET)
add_custom_target(umbra_version_header
  COMMAND ${CMAKE_COMMAND} -DUMBRA_BASE_VERSION=${PROJECT_VERSION} -DSRC=${CMAKE_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/umbra_version.h -DGIT_EXECUTABLE=${GIT_EXECUTABLE}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/umbra_version.h
  COMMENT "Stamping the version")

# physics/: libc and libm only, no I/O, no OpenMP.
file(GLOB UMBRA_PHYSICS_SRC CONFIGURE_DEPENDS src/physics/*.c)
add_library(umbra_physics STATIC ${UMBRA_PHYSICS_SRC})
target_include_directories(umbra_physics PUBLIC src)
target_link_libraries(umbra_physics PUBLIC m)

# io/: OpenEXR reading and writing; knows nothing about black holes.
file(GLOB UMBRA_IO_SRC CONFIGURE_DEPENDS src/io/*.c)
add_library(umbra_io STATIC ${UMBRA_IO_SRC})
target_include_directories(umbra_io PUBLIC src)
target_link_libraries(umbra_io PUBLIC PkgConfig::EXR)

# scene/: YAML -> validated scene struct.
file(GLOB UMBRA_SCENE_SRC CONFIGURE_DEPENDS src/scene/*.c)
# render/: camera, per-pixel loop, AOV table.
file(GLOB UMBRA_RENDER_SRC CONFIGURE_DEPENDS src/render/*.c)
add_library(umbra_core STATIC ${UMBRA_SCENE_SRC} ${UMBRA_RENDER_SRC})
target_include_directories(umbra_core PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(umbra_core PUBLIC umbra_physics umbra_io PkgConfig::YAML OpenMP::OpenMP_C m)
add_dependencies(umbra_core umbra_version_header)

add_executable(umbra-render src/cli/umbra_render.c)
target_link_libraries(umbra-render PRIVATE umbra_core)
add_executable(umbra-validate src/cli/umbra_validate.c)
target_link_libraries(umbra-validate PRIVATE umbra_core)
# The compositor's helper: a world sky map turned into the plate that stmap.R/G lens.
add_executable(umbra-plate tools/umbra_plate.c)
target_link_libraries(umbra-plate PRIVATE umbra_core)

include(GNUInstallDirs)
install(TARGETS umbra-render umbra-plate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

enable_testing()
add_subdirectory(src/tonemap)
install(TARGETS umbra-tonemap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
add_subdirectory(tests)
add_subdirectory(bench)
