# io/: input parsing, the command line, HDF5 results and the JSON summary. The only room that knows
# file formats.
# io/config/ holds the input (io/config.hpp): codecs, schema, INI reader, checks, formatters.
# io/study/ holds the studies (dati study): the study file, the plan, the case runners, the gatherer.
file(GLOB DATI_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/config/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/study/*.cpp)
list(REMOVE_ITEM DATI_IO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
list(FILTER DATI_IO_SOURCES EXCLUDE REGEX "/fuzz_[^/]*\\.cpp$")  # fuzz targets: below
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/io/version.hpp @ONLY)
# The embedded default input: the text of examples/paper-ice2.ini in a generated header (re-configured
# whenever the example changes).
set(DATI_DEFAULT_INPUT ${PROJECT_SOURCE_DIR}/examples/paper-ice2.ini)
file(READ ${DATI_DEFAULT_INPUT} DATI_DEFAULT_INPUT_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DATI_DEFAULT_INPUT})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/default_input.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/io/default_input.hpp @ONLY)
add_library(dati_io STATIC ${DATI_IO_SOURCES})
target_include_directories(dati_io PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(dati_io PUBLIC H5_USE_110_API)
target_link_libraries(dati_io PUBLIC dati_solver dati_model Boost::program_options dati_hdf5
                              nlohmann_json::nlohmann_json PRIVATE CHOLMOD::headers dati_warnings)

add_executable(dati ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(dati PRIVATE dati_io dati_warnings)
set_target_properties(dati PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The libFuzzer targets, clang only: the INI parser (io/fuzz_ini.cpp, corpus tests/fuzz/ini) and the
# result readers (io/fuzz_results.cpp, corpus tests/fuzz/results: a small real result file, the
# pristine seed its mutations are compared against, a small result with per-sleeper support values
# (supports.h5), and damaged files that once crashed a reader).
# `--target fuzz` builds both and runs each for DATI_FUZZ_SECONDS on a copy of its corpus (new
# inputs go to the copy, crashes to the build directory's fuzz-work/); a crash fails the target.
option(DATI_BUILD_FUZZ "Build the libFuzzer targets of the INI parser and the result readers (clang only)" OFF)
set(DATI_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs")
if(DATI_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "DATI_BUILD_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ (found ${CMAKE_CXX_COMPILER_ID})")
  endif()
  target_compile_options(dati_io PRIVATE -fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
  foreach(fuzzer ini results study)
    add_executable(dati_fuzz_${fuzzer} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${fuzzer}.cpp)
    target_compile_options(dati_fuzz_${fuzzer} PRIVATE -fsanitize=fuzzer,address -fno-omit-frame-pointer)
    target_link_options(dati_fuzz_${fuzzer} PRIVATE -fsanitize=fuzzer,address)
    target_link_libraries(dati_fuzz_${fuzzer} PRIVATE dati_io dati_warnings)
  endforeach()
  set(DATI_FUZZ_RESULT_SEED ${PROJECT_SOURCE_DIR}/tests/fuzz/results/run.h5)
  target_compile_definitions(dati_fuzz_results PRIVATE DATI_FUZZ_RESULT_SEED="${DATI_FUZZ_RESULT_SEED}")
  set(DATI_FUZZ_WORK ${PROJECT_BINARY_DIR}/fuzz-work)
  add_custom_target(fuzz
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${DATI_FUZZ_WORK}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${DATI_FUZZ_WORK}/ini ${DATI_FUZZ_WORK}/results ${DATI_FUZZ_WORK}/study
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/tests/fuzz/ini ${DATI_FUZZ_WORK}/ini
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/tests/fuzz/results ${DATI_FUZZ_WORK}/results
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/tests/fuzz/study ${DATI_FUZZ_WORK}/study
    COMMAND $<TARGET_FILE:dati_fuzz_ini> -max_total_time=${DATI_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -max_len=4096 -dict=${PROJECT_SOURCE_DIR}/tests/fuzz/ini.dict -artifact_prefix=${DATI_FUZZ_WORK}/ini-
            -print_final_stats=1 ${DATI_FUZZ_WORK}/ini
    COMMAND $<TARGET_FILE:dati_fuzz_results> -max_total_time=${DATI_FUZZ_SECONDS} -timeout=20 -rss_limit_mb=2048
            -artifact_prefix=${DATI_FUZZ_WORK}/results- -print_final_stats=1 ${DATI_FUZZ_WORK}/results
    COMMAND $<TARGET_FILE:dati_fuzz_study> -max_total_time=${DATI_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -max_len=4096 -dict=${PROJECT_SOURCE_DIR}/tests/fuzz/study.dict -artifact_prefix=${DATI_FUZZ_WORK}/study-
            -print_final_stats=1 ${DATI_FUZZ_WORK}/study
    DEPENDS dati_fuzz_ini dati_fuzz_results dati_fuzz_study
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    COMMENT "Fuzzing the INI parser, the result readers and the study file, for ${DATI_FUZZ_SECONDS} s each"
    VERBATIM)
endif()
