# GoogleTest suites registered with CTest, labelled unit, physics, stability, e2e.
# gouge_add_test(NAME SOURCES ... LIBS ... LABELS ...)
function(gouge_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main gouge_flags)
  target_compile_definitions(${name} PRIVATE GOUGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GOUGE_BINARY="$<TARGET_FILE:gouge>")
  include(GoogleTest)
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB GOUGE_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${GOUGE_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
