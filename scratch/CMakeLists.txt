# scratch/: a disk-backed store of variable-length records. Knows nothing of matrices.
# The block checksum is XXH3 (Debian's libxxhash-dev, cmake/FindXXHASH.cmake), an implementation
# detail: linked PRIVATE, so no other room sees xxhash.h.
find_package(XXHASH 0.8 REQUIRED)
file(GLOB DATI_SCRATCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dati_scratch STATIC ${DATI_SCRATCH_SOURCES})
target_include_directories(dati_scratch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dati_scratch PUBLIC Threads::Threads PRIVATE XXHASH::XXHASH dati_warnings)
