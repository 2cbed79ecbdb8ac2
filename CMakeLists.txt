cmake_minimum_required(VERSION 3.25)
project(juggler VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(JUGGLER_BUILD_TESTS "Build the tests" ON)
option(JUGGLER_BUILD_BENCH "Build the benchmarks" ON)
option(JUGGLER_BUILD_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)
# OFF: hal, rt_core, cfg and the drivers with their unit tests only, without the plant (Simbody,
# MuJoCo), the programs and the process-level tests: the aarch64 cross build (toolchain/aarch64.cmake).
option(JUGGLER_BUILD_PROGRAMS "Build the simulation, the programs and their tests" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
if(JUGGLER_BUILD_PROGRAMS)
  find_package(Simbody REQUIRED)
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the summary JSON (app/summary_json.hpp)
find_package(Threads REQUIRED)

# Warnings are fatal for project code; third-party headers come in as SYSTEM through imported targets.
add_library(juggler_warnings INTERFACE)
target_compile_options(juggler_warnings INTERFACE -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)

add_subdirectory(hal)
add_subdirectory(rt_core)
add_subdirectory(sim_backend)
# The drivers' generated code (nanopb, idlc) is C.
enable_language(C)
add_subdirectory(drivers)
add_subdirectory(cfg)
if(JUGGLER_BUILD_PROGRAMS)
  add_subdirectory(app)
  add_subdirectory(latency)
endif()
if(JUGGLER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(JUGGLER_BUILD_BENCH AND JUGGLER_BUILD_PROGRAMS)
  add_subdirectory(bench)
endif()
