# Coarse graining and the Cosserat parameter export (docs/theory/homogenization.md). Of dem/ it includes
# only the plain data it reads, the snapshot types of dem/snapshot.h (header only); it never links or
# calls the engine. Bad input is a gouge::InputError, key declarations are common/key_schema.h
# (library gouge_common).
file(GLOB GOUGE_HOMOGENIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GOUGE_HOMOGENIZE_SOURCES)
  add_library(gouge_homogenize ${GOUGE_HOMOGENIZE_SOURCES})
else()
  add_library(gouge_homogenize INTERFACE)
endif()
if(GOUGE_HOMOGENIZE_SOURCES)
  target_include_directories(gouge_homogenize PUBLIC ${PROJECT_SOURCE_DIR})
  # HDF5 only for the /profiles group of run.h5 (profile_output.cpp).
  target_include_directories(gouge_homogenize SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(gouge_homogenize PUBLIC gouge_common Eigen3::Eigen nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES}
                        VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                        PRIVATE gouge_flags)
endif()
