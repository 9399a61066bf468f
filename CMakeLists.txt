cmake_minimum_required(VERSION 3.22)
project(gouge VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GOUGE_WERROR "Treat warnings in gouge's own code as errors" ON)
option(GOUGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GOUGE_NATIVE "Optimise for the build machine (-march=native)" OFF)

# ---- dependencies: all Debian 12 packages (scripts/install-deps.sh) --------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel IOXML IOImage RenderingCore RenderingOpenGL2
  InteractionStyle FiltersSources FiltersGeneral RenderingAnnotation RenderingFreeType)
find_package(GTest REQUIRED)
find_package(toml11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Python3 COMPONENTS Interpreter)

# ---- flags for gouge's own targets (dependencies' headers are included as SYSTEM) --------------------
add_library(gouge_flags INTERFACE)
target_compile_options(gouge_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(GOUGE_WERROR)
  target_compile_options(gouge_flags INTERFACE -Werror)
endif()
if(GOUGE_NATIVE)
  target_compile_options(gouge_flags INTERFACE -march=native)
endif()
if(GOUGE_SANITIZE)
  target_compile_options(gouge_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                               -fno-sanitize-recover=undefined)
  target_link_options(gouge_flags INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(common)
add_subdirectory(dem)
add_subdirectory(homogenize)
add_subdirectory(cosserat)
add_subdirectory(study)
add_subdirectory(apps)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
