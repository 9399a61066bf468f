# 1D Cosserat shear layer on PETSc (SCIENCE.md section 3). Sources are added as they land.
file(GLOB GOUGE_COSSERAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GOUGE_COSSERAT_SOURCES)
  add_library(gouge_cosserat ${GOUGE_COSSERAT_SOURCES})
  target_include_directories(gouge_cosserat PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gouge_cosserat PUBLIC PkgConfig::PETSC MPI::MPI_CXX Eigen3::Eigen
                        nlohmann_json::nlohmann_json PRIVATE gouge_flags)
else()
  add_library(gouge_cosserat INTERFACE)
endif()
