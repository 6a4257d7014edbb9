# scratch/: a disk-backed store of variable-length records. Knows nothing of matrices.
file(GLOB DATI_SCRATCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dati_scratch STATIC ${DATI_SCRATCH_SOURCES})
target_include_directories(dati_scratch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dati_scratch PUBLIC Threads::Threads PRIVATE dati_warnings)
