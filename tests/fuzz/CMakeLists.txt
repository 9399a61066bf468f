# libFuzzer targets for the scene parser and the JSON reader, each bounded in time as a CTest. CMake
# cannot mix two C++ compilers in one project, so each target is built by a custom command that calls
# clang++ directly on the reader's sources, with ASan and UBSan; skipped when clang++ is not installed.
find_program(GOUGE_FUZZ_CLANGXX NAMES clang++-14 clang++)
if(NOT GOUGE_FUZZ_CLANGXX)
  message(STATUS "clang++ not found: the fuzzers are not built")
  return()
endif()

set(fuzz_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_scene.cpp
    ${PROJECT_SOURCE_DIR}/dem/scene.cpp
    ${PROJECT_SOURCE_DIR}/dem/scene_schema.cpp
    ${PROJECT_SOURCE_DIR}/dem/scene_checks.cpp
    ${PROJECT_SOURCE_DIR}/common/input_limits.cpp
    ${PROJECT_SOURCE_DIR}/common/input_error.cpp
    ${PROJECT_SOURCE_DIR}/common/toml_input.cpp
    ${PROJECT_SOURCE_DIR}/common/key_schema.cpp
    ${PROJECT_SOURCE_DIR}/common/toml_keys.cpp
    ${PROJECT_SOURCE_DIR}/dem/time_step.cpp)
get_target_property(eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
get_target_property(toml_includes toml11::toml11 INTERFACE_INCLUDE_DIRECTORIES)
set(fuzz_includes -I${PROJECT_SOURCE_DIR})
foreach(dir ${eigen_includes} ${toml_includes})
  # the compiler's own system folder must not be re-declared (#include_next in libstdc++ breaks)
  if(NOT dir STREQUAL "/usr/include" AND NOT dir STREQUAL "/usr/local/include")
    list(APPEND fuzz_includes -isystem ${dir})
  endif()
endforeach()
set(fuzz_binary ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scene)
add_custom_command(
  OUTPUT ${fuzz_binary}
  COMMAND ${GOUGE_FUZZ_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          -Wall -Wextra -Werror -Wno-unused-parameter ${fuzz_includes} ${fuzz_sources} -o ${fuzz_binary}
  DEPENDS ${fuzz_sources} ${PROJECT_SOURCE_DIR}/dem/scene.h ${PROJECT_SOURCE_DIR}/dem/scene_schema.h
          ${PROJECT_SOURCE_DIR}/common/input_error.h ${PROJECT_SOURCE_DIR}/dem/time_step.h
          ${PROJECT_SOURCE_DIR}/common/toml_input.h
  COMMENT "clang++ libFuzzer target for the scene parser"
  VERBATIM)
add_custom_target(fuzz_scene_target ALL DEPENDS ${fuzz_binary})

# the corpus grows in the build folder; data/scenes/*.toml and regressions/ (inputs that once crashed
# it) are the read-only seeds. The seed is fixed so that CI runs the same inputs each time (a failure
# there is then reproducible); bench/fuzz_long.sh explores with fresh seeds for as long as one wants.
set(fuzz_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus)
file(MAKE_DIRECTORY ${fuzz_corpus})
add_test(NAME fuzz_scene_parser
         COMMAND ${fuzz_binary} -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -max_len=8192
                 -dict=${CMAKE_CURRENT_SOURCE_DIR}/scene.dict -print_final_stats=1 -seed=20261212
                 ${fuzz_corpus} ${PROJECT_SOURCE_DIR}/data/scenes ${CMAKE_CURRENT_SOURCE_DIR}/regressions)
set_tests_properties(fuzz_scene_parser PROPERTIES LABELS "unit;fuzz" TIMEOUT 120
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")

# The JSON reader (params.json and every result file): common/json_input with its limits.
set(fuzz_json_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_json.cpp ${PROJECT_SOURCE_DIR}/common/json_input.cpp
                      ${PROJECT_SOURCE_DIR}/common/input_limits.cpp ${PROJECT_SOURCE_DIR}/common/input_error.cpp)
get_target_property(json_includes nlohmann_json::nlohmann_json INTERFACE_INCLUDE_DIRECTORIES)
set(fuzz_json_includes -I${PROJECT_SOURCE_DIR})
foreach(dir ${json_includes})
  if(NOT dir STREQUAL "/usr/include" AND NOT dir STREQUAL "/usr/local/include")
    list(APPEND fuzz_json_includes -isystem ${dir})
  endif()
endforeach()
set(fuzz_json_binary ${CMAKE_CURRENT_BINARY_DIR}/fuzz_json)
add_custom_command(
  OUTPUT ${fuzz_json_binary}
  COMMAND ${GOUGE_FUZZ_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
          -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
          -Wall -Wextra -Werror -Wno-unused-parameter ${fuzz_json_includes} ${fuzz_json_sources} -o ${fuzz_json_binary}
  DEPENDS ${fuzz_json_sources} ${PROJECT_SOURCE_DIR}/common/json_input.h ${PROJECT_SOURCE_DIR}/common/input_limits.h
          ${PROJECT_SOURCE_DIR}/common/input_error.h
  COMMENT "clang++ libFuzzer target for the JSON reader"
  VERBATIM)
add_custom_target(fuzz_json_target ALL DEPENDS ${fuzz_json_binary})
set(fuzz_json_corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_json)
file(MAKE_DIRECTORY ${fuzz_json_corpus})
add_test(NAME fuzz_json_reader
         COMMAND ${fuzz_json_binary} -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -max_len=8192
                 -dict=${CMAKE_CURRENT_SOURCE_DIR}/json.dict -print_final_stats=1 -seed=20261212
                 ${fuzz_json_corpus} ${CMAKE_CURRENT_SOURCE_DIR}/json_seeds)
set_tests_properties(fuzz_json_reader PROPERTIES LABELS "unit;fuzz" TIMEOUT 120
                     ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
