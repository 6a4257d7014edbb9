# model/: the physics of track and vehicles. No files, no solvers.
file(GLOB DATI_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dati_model STATIC ${DATI_MODEL_SOURCES})
target_include_directories(dati_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dati_model PUBLIC Eigen3::Eigen PRIVATE dati_warnings)
