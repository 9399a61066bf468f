# The bottom layer: what dem/, homogenize/ and cosserat/ share without depending on one another. The
# input-error type, the TOML and JSON readers with their input limits, the declaration and check of
# input keys (scenes, params.json, solver settings) with its TOML and JSON adapters, the shared
# constants, and the string attributes of the HDF5 files. It includes nothing of the three libraries
# above it.
file(GLOB GOUGE_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gouge_common ${GOUGE_COMMON_SOURCES})
target_include_directories(gouge_common PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gouge_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(gouge_common PUBLIC toml11::toml11 nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES}
                      PRIVATE gouge_flags)
