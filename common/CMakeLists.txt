# What dem/, homogenize/ and cosserat/ share without depending on one another: the input-error type and
# the TOML and JSON readers and their input limits. homogenize/ and cosserat/ link this library, never the engine.
file(GLOB GOUGE_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(gouge_common ${GOUGE_COMMON_SOURCES})
target_include_directories(gouge_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(gouge_common PUBLIC toml11::toml11 nlohmann_json::nlohmann_json PRIVATE gouge_flags)
