# Coarse graining and Cosserat parameter export (SCIENCE.md section 1-2). Sources are added as they land.
# dem/scene_error.cpp is compiled in as well: homogenize throws gouge::SceneError for bad input
# (params.json, options) and must not link the whole engine (ARCHITECTURE.md: it never calls dem/).
file(GLOB GOUGE_HOMOGENIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GOUGE_HOMOGENIZE_SOURCES)
  add_library(gouge_homogenize ${GOUGE_HOMOGENIZE_SOURCES} ${PROJECT_SOURCE_DIR}/dem/scene_error.cpp)
else()
  add_library(gouge_homogenize INTERFACE)
endif()
if(GOUGE_HOMOGENIZE_SOURCES)
  target_include_directories(gouge_homogenize PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gouge_homogenize PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE gouge_flags)
endif()
