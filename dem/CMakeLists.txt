file(GLOB GOUGE_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
                                              ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(gouge_dem ${GOUGE_DEM_SOURCES})
target_include_directories(gouge_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gouge_dem PUBLIC Eigen3::Eigen toml11::toml11 OpenMP::OpenMP_CXX
                      PRIVATE gouge_flags)
