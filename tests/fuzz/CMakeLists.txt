# The libFuzzer harnesses: a project of their own, configured with clang in a sub-build
# (build/fuzz) by the fuzz_build test, so that the main build keeps its compiler (gcc).
# Standalone use: cmake -S tests/fuzz -B build-fuzz -DCMAKE_C_COMPILER=clang
cmake_minimum_required(VERSION 3.18)
project(umbra_fuzz LANGUAGES C)

if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer); configure with -DCMAKE_C_COMPILER=clang")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
get_filename_component(UMBRA_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

# The project's code is instrumented for coverage (fuzzer-no-link) and checked by ASan and
# UBSan; any UBSan report is a finding (no recovery). -O1 keeps stacks readable and runs fast.
set(FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
add_compile_options(-g -O1 ${FUZZ_SANITIZE} -fsanitize=fuzzer-no-link
                    -Wall -Wextra -Wno-unused-parameter -Wno-unknown-pragmas)
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(PkgConfig REQUIRED)
pkg_check_modules(EXR REQUIRED IMPORTED_TARGET OpenEXR)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)

# One static archive of the libraries the loaders live in: a harness links only the objects it
# needs (the renderer's OpenMP loop is never pulled in).
file(GLOB FUZZ_LIB_SRC CONFIGURE_DEPENDS ${UMBRA_ROOT}/src/physics/*.c ${UMBRA_ROOT}/src/io/*.c
     ${UMBRA_ROOT}/src/aov/*.c ${UMBRA_ROOT}/src/scene/*.c ${UMBRA_ROOT}/src/render/*.c)
add_library(umbra_fuzz_lib STATIC ${FUZZ_LIB_SRC})
target_include_directories(umbra_fuzz_lib PUBLIC ${UMBRA_ROOT}/src)
target_link_libraries(umbra_fuzz_lib PUBLIC PkgConfig::EXR PkgConfig::YAML m)

foreach(name fuzz_scene_text fuzz_scene_set fuzz_exr_read)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE umbra_fuzz_lib)
  target_link_options(${name} PRIVATE ${FUZZ_SANITIZE} -fsanitize=fuzzer)
endforeach()
