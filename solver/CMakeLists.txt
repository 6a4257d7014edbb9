# solver/: linear solvers (frontal, variable band, CHOLMOD), static solve and time integration.
file(GLOB DATI_SOLVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/dynamics/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/settlement/*.cpp)
add_library(dati_solver STATIC ${DATI_SOLVER_SOURCES})
target_include_directories(dati_solver PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dati_solver PUBLIC dati_model dati_scratch Eigen3::Eigen
                                  PRIVATE CHOLMOD::headers ${CMAKE_DL_LIBS} dati_warnings)

# solver/linear/frontal/: the frontal solver, one layer per file (frontal_solver.hpp there is the face).
file(GLOB DATI_SOLVER_FRONTAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/linear/frontal/*.cpp)
target_sources(dati_solver PRIVATE ${DATI_SOLVER_FRONTAL_SOURCES})
