# Cosserat suites. They use their own main (test_main.cpp: PETSc initialised around RUN_ALL_TESTS), so
# they do not go through gouge_add_test, which links GTest::gtest_main.
include(GoogleTest)
function(gouge_cosserat_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  target_link_libraries(${name} PRIVATE gouge_cosserat GTest::gtest gouge_flags)
  target_compile_definitions(${name} PRIVATE GOUGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

gouge_cosserat_test(test_cosserat_unit SOURCES test_material.cpp
                    LABELS unit)
gouge_cosserat_test(test_cosserat_physics SOURCES test_elastic.cpp test_plastic.cpp test_band.cpp LABELS physics)
