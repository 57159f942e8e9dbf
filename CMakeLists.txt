cmake_minimum_required(VERSION 3.20)
project(pebbledem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PEBBLEDEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PEBBLEDEM_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(PEBBLEDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PEBBLEDEM_NATIVE "Tune for the build machine's CPU (-march=native)" OFF)
option(PEBBLEDEM_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh)" OFF)
# MPI domain decomposition (docs/scaling.md): `mpirun -np N pebbledem run ...`. Off: no MPI code is
# compiled (src/parallel/ builds its serial stubs) and the binary runs serially as always.
option(PEBBLEDEM_MPI "Build with MPI domain decomposition (needs libopenmpi-dev)" OFF)
# Precompiled headers for the heavy header-only libraries (CLI11, nlohmann json, fmt, GoogleTest)
# in the command line and the tests: a clean build is paid three times in CI (docs/reliability.md).
option(PEBBLEDEM_PCH "Precompile the common third-party headers" ON)
# Unity builds of the command line and the test executables (each folder's files in one translation
# unit): a third of the compile time of theirs. The library is left to CMAKE_UNITY_BUILD (on in the
# sanitizer and fuzz builds of CI, off by default so that the engine's code generation is the
# measured one of docs/performance.md).
option(PEBBLEDEM_UNITY "Unity-build the command line and the tests" ON)

set(PEBBLEDEM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# Floating point (docs/performance.md): no fused multiply-adds, so that results are the same with
# and without -march=native and in the vector and scalar paths of a loop; sqrt without errno, so
# that the contact kernels vectorise. Neither changes a result of the default build.
add_compile_options(-ffp-contract=off -fno-math-errno)
if(PEBBLEDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PEBBLEDEM_FUZZ)
  # Coverage instrumentation for the library, sanitizers everywhere; the targets add the fuzzer main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(PEBBLEDEM_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
if(PEBBLEDEM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

# The physics library: every folder of src/ except cli/, one purpose per file.
file(GLOB_RECURSE PEBBLEDEM_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/src/common/*.cpp
  ${CMAKE_SOURCE_DIR}/src/physics/*.cpp
  ${CMAKE_SOURCE_DIR}/src/crushtest/*.cpp
  ${CMAKE_SOURCE_DIR}/src/stats/*.cpp
  ${CMAKE_SOURCE_DIR}/src/dem/*.cpp
  ${CMAKE_SOURCE_DIR}/src/scenario/*.cpp
  ${CMAKE_SOURCE_DIR}/src/analysis/*.cpp
  ${CMAKE_SOURCE_DIR}/src/io/*.cpp
  ${CMAKE_SOURCE_DIR}/src/parallel/*.cpp)
add_library(pebbledem_lib STATIC ${PEBBLEDEM_LIB_SOURCES})
target_include_directories(pebbledem_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_compile_options(pebbledem_lib PRIVATE ${PEBBLEDEM_WARNINGS})
target_compile_definitions(pebbledem_lib PUBLIC PEBBLEDEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(pebbledem_lib PUBLIC OpenMP::OpenMP_CXX Threads::Threads fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
if(PEBBLEDEM_MPI)
  target_link_libraries(pebbledem_lib PUBLIC MPI::MPI_CXX)
  target_compile_definitions(pebbledem_lib PUBLIC PEBBLEDEM_HAVE_MPI=1)
endif()

# The single executable: each src/cli/*.cpp registers one subcommand with the registry.
file(GLOB PEBBLEDEM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(pebbledem ${PEBBLEDEM_CLI_SOURCES})
target_compile_options(pebbledem PRIVATE ${PEBBLEDEM_WARNINGS})
target_link_libraries(pebbledem PRIVATE pebbledem_lib CLI11::CLI11)
if(PEBBLEDEM_UNITY)
  set_target_properties(pebbledem PROPERTIES UNITY_BUILD ON)
endif()
if(PEBBLEDEM_PCH)
  target_precompile_headers(pebbledem PRIVATE <CLI/CLI.hpp> <fmt/format.h> <nlohmann/json.hpp>
                            <iostream> <filesystem> <string> <vector>)
endif()

if(PEBBLEDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PEBBLEDEM_FUZZ)
  add_subdirectory(fuzz)
endif()
if(PEBBLEDEM_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
