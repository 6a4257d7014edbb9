# io/: input parsing, the command line, HDF5 results and the JSON summary. The only room that knows
# file formats.
file(GLOB DATI_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM DATI_IO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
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
target_link_libraries(dati_io PUBLIC dati_solver dati_model Boost::program_options hdf5::hdf5 hdf5::hdf5_hl
                              nlohmann_json::nlohmann_json PRIVATE CHOLMOD::CHOLMOD dati_warnings)

add_executable(dati ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(dati PRIVATE dati_io dati_warnings)
set_target_properties(dati PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
