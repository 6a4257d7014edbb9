cmake_minimum_required(VERSION 3.25)
project(dati VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(DATI_WERROR "Treat compiler warnings as errors" OFF)
option(DATI_BUILD_TESTS "Build the test suite" ON)
option(DATI_BUILD_BENCH "Build the benchmarks in bench/" OFF)
set(DATI_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined")

# Warnings for every target of the project (not for third-party code).
add_library(dati_warnings INTERFACE)
target_compile_options(dati_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                               -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual)
if(DATI_WERROR)
  target_compile_options(dati_warnings INTERFACE -Werror)
endif()
if(DATI_SANITIZE)
  target_compile_options(dati_warnings INTERFACE -fsanitize=${DATI_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(dati_warnings INTERFACE -fsanitize=${DATI_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(HDF5 REQUIRED COMPONENTS C HL)
find_package(CHOLMOD REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(LAPACK REQUIRED)
find_package(Threads REQUIRED)

# Version and git commit, compiled into the binary for provenance.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE DATI_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DATI_GIT_COMMIT)
  set(DATI_GIT_COMMIT "unknown")
endif()

add_subdirectory(model)
add_subdirectory(scratch)
add_subdirectory(solver)
add_subdirectory(io)

if(DATI_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DATI_BUILD_BENCH)
  add_subdirectory(bench)
endif()
