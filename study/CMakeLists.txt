# Parameter studies: study files, scene overrides, the MPI run executor, aggregation.
# Links the engine (it runs scenes in-process) but not homogenize's driver: each finished run is
# homogenized by spawning `gouge homogenize` (see executor.cpp).
file(GLOB GOUGE_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gouge_study ${GOUGE_STUDY_SOURCES})
target_include_directories(gouge_study PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gouge_study SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(gouge_study PUBLIC gouge_dem gouge_common toml11::toml11 MPI::MPI_CXX
                      nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES} PRIVATE gouge_flags)
