# The 1D Cosserat shear layer on PETSc (docs/theory/cosserat.md). Its only input is the parameter record
# (params.json) and the solver settings, so it includes nothing of dem/ and links gouge_common for the
# input-error type and the key declarations.
file(GLOB GOUGE_COSSERAT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GOUGE_COSSERAT_SOURCES)
  add_library(gouge_cosserat ${GOUGE_COSSERAT_SOURCES})
  target_include_directories(gouge_cosserat PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(gouge_cosserat SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(gouge_cosserat PUBLIC gouge_common PkgConfig::PETSC MPI::MPI_CXX Eigen3::Eigen
                        nlohmann_json::nlohmann_json
                        PRIVATE toml11::toml11 ${HDF5_C_LIBRARIES} VTK::CommonCore VTK::CommonDataModel
                                VTK::IOXML gouge_flags)
else()
  add_library(gouge_cosserat INTERFACE)
endif()
