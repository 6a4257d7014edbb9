# One GoogleTest executable per tests/<room>_<topic>_test.cpp file, linked to its room's library
# (model_, scratch_, solver_, io_); every test is registered with ctest through
# gtest_discover_tests. Tests run with one OpenBLAS thread so that results compare bit for bit.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB DATI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${DATI_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX MATCH "^[a-z]+" room ${name})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE dati_${room} GTest::gtest GTest::gtest_main GTest::gmock dati_warnings)
  target_compile_definitions(${name} PRIVATE DATI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(environment "OPENBLAS_NUM_THREADS=1")
  if(room STREQUAL "io")
    add_dependencies(${name} dati)
    target_compile_definitions(${name} PRIVATE DATI_EXE="$<TARGET_FILE:dati>")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${environment}")
endforeach()

# tools/plot: draws the paper's figures from synthetic and real result files (Debian's python3-h5py).
if(EXISTS /usr/bin/python3)
  add_test(NAME tools_plot COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_test.py)
  set_tests_properties(tools_plot PROPERTIES TIMEOUT 300 ENVIRONMENT "DATI_EXE=$<TARGET_FILE:dati>;OPENBLAS_NUM_THREADS=1")
endif()

# The XDMF file in ParaView's three XDMF readers (Debian's python3-paraview, installed by
# tools/setup.sh test): exits 77 (skipped) when ParaView's Python modules are not importable. No X
# display needed: the script removes DISPLAY before importing ParaView (readers only).
if(EXISTS /usr/bin/python3)
  add_test(NAME xdmf_paraview COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/xdmf_paraview_test.py)
  set_tests_properties(xdmf_paraview PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
                       ENVIRONMENT "DATI_EXE=$<TARGET_FILE:dati>;OPENBLAS_NUM_THREADS=1")
endif()

# A study run as a Slurm job array on a real single-node cluster that the test starts in a temporary
# directory and stops (tests/slurm_cluster.sh; Debian's slurm-wlm and munge, installed by
# tools/setup.sh test), against the same plan run locally: exits 77 (skipped) without them or when not
# run as root. RUN_SERIAL: the array's tasks take every core, and timings are printed.
add_test(NAME slurm_study COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm_study_test.sh $<TARGET_FILE:dati>
                                  ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_study PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                     ENVIRONMENT "OPENBLAS_NUM_THREADS=1")
