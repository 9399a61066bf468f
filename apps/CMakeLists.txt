# One binary, one file per sub-command. apps/ holds wiring only; physics lives in the libraries.
file(GLOB GOUGE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gouge ${GOUGE_APP_SOURCES})
target_link_libraries(gouge PRIVATE gouge_dem gouge_study gouge_homogenize gouge_cosserat CLI11::CLI11 gouge_flags
                      VTK::RenderingCore VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::IOImage
                      VTK::FiltersSources VTK::RenderingAnnotation VTK::RenderingFreeType)
target_compile_definitions(gouge PRIVATE GOUGE_VERSION="${PROJECT_VERSION}"
                                         GOUGE_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts"
                                         GOUGE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# `gouge render`: VTK's object factories pick the OpenGL2 implementations of the rendering classes
vtk_module_autoinit(TARGETS gouge MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType)
