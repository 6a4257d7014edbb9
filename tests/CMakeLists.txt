# One GoogleTest executable per tests/<room>_<topic>_test.cpp file; every test is registered with
# ctest through gtest_discover_tests. Tests that compare bit for bit run with one OpenBLAS thread.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB DATI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${DATI_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE dati_io dati_solver dati_model dati_scratch GTest::gtest GTest::gtest_main dati_warnings)
  target_compile_definitions(${name} PRIVATE DATI_SOURCE_DIR="${PROJECT_SOURCE_DIR}" DATI_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OPENBLAS_NUM_THREADS=1;DATI_EXE=$<TARGET_FILE:dati>")
endforeach()
