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

# Every multiply and add rounds on its own: no fused multiply-add contracted from a * b + c. The
# default x86-64 target has no FMA anyway; the kernels' AVX-512 clones (x86-64-v4) would, and the
# results would then depend on the CPU a run lands on.
add_compile_options(-ffp-contract=off)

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
# HDF5 is linked from its static archives when they are installed (Debian's libhdf5-dev ships them):
# the shared libhdf5 loads libcurl, gnutls, krb5 and some twenty more libraries for its S3 driver,
# which dati never uses, and loading them costs every process about 7 ms of start. From the archives
# the linker takes only the objects dati calls, and --as-needed drops the libraries none of them need.
# The fuzz build (DATI_BUILD_FUZZ, io/CMakeLists.txt) links the shared library: with the static
# archive, libFuzzer's leak check after each input reports blocks from HDF5's free lists (H5FL),
# which it does not with the shared library (the ASan build's check at exit reports none).
option(DATI_STATIC_HDF5 "Link HDF5 from its static archives when they are installed" ON)
add_library(dati_hdf5 INTERFACE)
set(dati_hdf5_libraries ${HDF5_HL_LIBRARIES} ${HDF5_C_LIBRARIES})
if(DATI_STATIC_HDF5 AND NOT DATI_BUILD_FUZZ)
  set(dati_hdf5_static "")
  foreach(library IN LISTS dati_hdf5_libraries)
    string(REGEX REPLACE "/lib(hdf5(_hl)?)\\.so$" "/lib\\1.a" archive "${library}")
    if(NOT archive STREQUAL library AND NOT EXISTS "${archive}")
      set(dati_hdf5_static "")
      break()
    endif()
    list(APPEND dati_hdf5_static "${archive}")
  endforeach()
  if(dati_hdf5_static)
    set(dati_hdf5_libraries ${dati_hdf5_static})
    target_link_options(dati_hdf5 INTERFACE "LINKER:--as-needed")
    message(STATUS "HDF5 linked from its static archives")
  endif()
endif()
target_link_libraries(dati_hdf5 INTERFACE ${dati_hdf5_libraries})
target_include_directories(dati_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(dati_hdf5 INTERFACE ${HDF5_DEFINITIONS})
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
