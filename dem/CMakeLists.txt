# The DEM engine: scenes, the shear cell, its run folder. It builds on gouge_common only; homogenize/
# and cosserat/ never link it (homogenize reads its plain snapshot types, dem/snapshot.h).
file(GLOB GOUGE_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
                                              ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_library(gouge_dem ${GOUGE_DEM_SOURCES})
target_include_directories(gouge_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gouge_dem SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
# VTK's imported targets carry their include folders as SYSTEM, so its warnings do not meet -Werror.
target_link_libraries(gouge_dem PUBLIC gouge_common Eigen3::Eigen toml11::toml11 OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES}
                      VTK::CommonCore VTK::CommonDataModel VTK::IOXML
                      PRIVATE gouge_flags)
target_compile_definitions(gouge_dem PRIVATE GOUGE_VERSION_STRING="${PROJECT_VERSION}")
# The batched contact loop (dem/contact/contact_batch.h, instantiated in kernel_registry.cpp) vectorises
# only if sqrt need not set errno and if GCC may compute both arms of a select (it turns some selects
# into branches around a division, which it will not if-convert while floating-point traps count).
# Neither option changes a value: sqrt is correctly rounded either way, and traps are never enabled.
set_source_files_properties(kernel_registry.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
