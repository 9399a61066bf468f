# libFuzzer targets for every reader of user input: the scene parser, the JSON reader, the study file,
# the restart reader, the snapshot reader (what homogenize reads from a run folder) and params.json as
# `gouge cosserat` reads it. Each is bounded in time as a CTest. CMake cannot mix two C++ compilers in
# one project, so each target is built by a custom command that calls clang++ directly on the reader's
# sources (and on the few engine sources they need, with clang's OpenMP, libomp), with ASan and UBSan;
# skipped when clang++ is not installed.
find_program(GOUGE_FUZZ_CLANGXX NAMES clang++-14 clang++)
if(NOT GOUGE_FUZZ_CLANGXX)
  message(STATUS "clang++ not found: the fuzzers are not built")
  return()
endif()

# every header a reader may include: a change to any of them rebuilds the fuzzers
file(GLOB_RECURSE fuzz_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/common/*.h ${PROJECT_SOURCE_DIR}/dem/*.h
     ${PROJECT_SOURCE_DIR}/study/*.h ${PROJECT_SOURCE_DIR}/cosserat/*.h ${CMAKE_CURRENT_SOURCE_DIR}/*.h)

# the dependencies' include folders as -isystem (the compiler's own system folder must not be
# re-declared: #include_next in libstdc++ breaks)
function(gouge_fuzz_includes out)
  set(flags -I${PROJECT_SOURCE_DIR})
  foreach(target ${ARGN})
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    foreach(dir ${dirs})
      if(NOT dir STREQUAL "/usr/include" AND NOT dir STREQUAL "/usr/local/include")
        list(APPEND flags -isystem ${dir})
      endif()
    endforeach()
  endforeach()
  set(${out} ${flags} PARENT_SCOPE)
endfunction()

# gouge_add_fuzzer(NAME TEST test_name SOURCES ... FLAGS ... SEEDS dir ... [DICT file] [MAX_LEN n])
# builds tests/fuzz/fuzz_NAME.cpp with SOURCES into build/tests/fuzz/fuzz_NAME and registers TEST: 20 s
# of fuzzing from a fixed seed (a failure is reproducible) over a corpus that grows in the build folder,
# starting from the read-only SEEDS (example inputs) and regressions/NAME (the inputs that once
# crashed or hung it). bench/fuzz_long.sh explores with fresh seeds for as long as one wants.
function(gouge_add_fuzzer name)
  cmake_parse_arguments(F "" "TEST;DICT;MAX_LEN" "SOURCES;FLAGS;SEEDS" ${ARGN})
  set(binary ${CMAKE_CURRENT_BINARY_DIR}/fuzz_${name})
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp ${F_SOURCES})
  add_custom_command(
    OUTPUT ${binary}
    COMMAND ${GOUGE_FUZZ_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -Wall -Wextra -Werror -Wno-unused-parameter ${F_FLAGS} ${sources} -o ${binary}
    DEPENDS ${sources} ${fuzz_headers}
    COMMENT "clang++ libFuzzer target fuzz_${name}"
    VERBATIM)
  add_custom_target(fuzz_${name}_target ALL DEPENDS ${binary})
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  file(MAKE_DIRECTORY ${corpus})
  set(options -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -seed=20261212)
  if(F_MAX_LEN)
    list(APPEND options -max_len=${F_MAX_LEN})
  else()
    list(APPEND options -max_len=8192)
  endif()
  if(F_DICT)
    list(APPEND options -dict=${F_DICT})
  endif()
  file(GLOB regressions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name}/*)
  if(regressions)
    list(APPEND F_SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME ${F_TEST} COMMAND ${binary} ${options} ${corpus} ${F_SEEDS})
  set_tests_properties(${F_TEST} PROPERTIES LABELS "unit;fuzz" TIMEOUT 120
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
  # every input that once crashed the reader is replayed on its own too (a run of each, no mutation):
  # a regression fails by name even when the fuzzing run above happens to pass
  if(regressions)
    add_test(NAME ${F_TEST}_regressions COMMAND ${binary} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(${F_TEST}_regressions PROPERTIES LABELS "unit;fuzz" TIMEOUT 120
                         ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1")
  endif()
endfunction()

set(scene_sources
    ${PROJECT_SOURCE_DIR}/dem/scene.cpp
    ${PROJECT_SOURCE_DIR}/dem/scene_schema.cpp
    ${PROJECT_SOURCE_DIR}/dem/scene_checks.cpp
    ${PROJECT_SOURCE_DIR}/dem/time_step.cpp
    ${PROJECT_SOURCE_DIR}/common/input_limits.cpp
    ${PROJECT_SOURCE_DIR}/common/input_error.cpp
    ${PROJECT_SOURCE_DIR}/common/toml_input.cpp
    ${PROJECT_SOURCE_DIR}/common/key_schema.cpp
    ${PROJECT_SOURCE_DIR}/common/toml_keys.cpp)
gouge_fuzz_includes(scene_includes Eigen3::Eigen toml11::toml11)

# The scene parser (dem/scene.cpp with its schema and checks).
gouge_add_fuzzer(scene TEST fuzz_scene_parser SOURCES ${scene_sources} FLAGS ${scene_includes}
                 DICT ${CMAKE_CURRENT_SOURCE_DIR}/scene.dict
                 SEEDS ${PROJECT_SOURCE_DIR}/data/scenes)

# The JSON reader (params.json and every result file): common/json_input with its limits.
gouge_fuzz_includes(json_includes nlohmann_json::nlohmann_json)
gouge_add_fuzzer(json TEST fuzz_json_reader
                 SOURCES ${PROJECT_SOURCE_DIR}/common/json_input.cpp ${PROJECT_SOURCE_DIR}/common/input_limits.cpp
                         ${PROJECT_SOURCE_DIR}/common/input_error.cpp
                 FLAGS ${json_includes} DICT ${CMAKE_CURRENT_SOURCE_DIR}/json.dict
                 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/json_seeds)

# The study file (study/study_file.cpp and its overrides over the scene parser). The harness writes
# each input as studies/fuzz.toml next to a copy of data/scenes; the seeds are small studies on
# ../scenes/tiny.toml (micro.toml as data/studies has it, named sets with points, the least study).
gouge_add_fuzzer(study TEST fuzz_study_reader
                 SOURCES ${scene_sources} ${PROJECT_SOURCE_DIR}/study/study_file.cpp
                         ${PROJECT_SOURCE_DIR}/study/overrides.cpp
                 FLAGS ${scene_includes} -DGOUGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                 DICT ${CMAKE_CURRENT_SOURCE_DIR}/study.dict
                 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/study_seeds)

# The restart reader (dem/restart.cpp) and the neighbour list it restores and a resumed run rebuilds
# (dem/neighbor_list.cpp, built with clang's OpenMP). The seeds are the two restart files of a run of
# 100 grains (seed_run.toml says how they are made).
gouge_add_fuzzer(restart TEST fuzz_restart_reader
                 SOURCES ${PROJECT_SOURCE_DIR}/dem/restart.cpp ${PROJECT_SOURCE_DIR}/dem/run_identity.cpp
                         ${PROJECT_SOURCE_DIR}/dem/neighbor_list.cpp
                         ${PROJECT_SOURCE_DIR}/dem/particles.cpp ${PROJECT_SOURCE_DIR}/common/input_error.cpp
                         ${PROJECT_SOURCE_DIR}/common/key_schema.cpp
                 FLAGS ${scene_includes} -fopenmp
                 MAX_LEN 65536
                 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/restart_seeds)

# The snapshot reader (dem/writers/run_h5.cpp, with the run identity it checks) and what homogenize
# computes first from each snapshot (homogenize/profiles.cpp: its grid and profile). The input
# describes a snapshot rather than being the file (fuzz_snapshot.cpp says why); the seeds are
# descriptions made of random bytes.
gouge_fuzz_includes(snapshot_includes Eigen3::Eigen toml11::toml11 nlohmann_json::nlohmann_json)
set(snapshot_hdf5_includes)
foreach(dir ${HDF5_INCLUDE_DIRS})
  list(APPEND snapshot_hdf5_includes -isystem ${dir})
endforeach()
gouge_add_fuzzer(snapshot TEST fuzz_snapshot_reader
                 SOURCES ${PROJECT_SOURCE_DIR}/dem/writers/run_h5.cpp ${PROJECT_SOURCE_DIR}/dem/run_identity.cpp
                         ${PROJECT_SOURCE_DIR}/dem/timeseries.cpp
                         ${PROJECT_SOURCE_DIR}/common/h5_string_attribute.cpp ${PROJECT_SOURCE_DIR}/common/input_error.cpp
                         ${PROJECT_SOURCE_DIR}/common/key_schema.cpp
                         ${PROJECT_SOURCE_DIR}/homogenize/profiles.cpp ${PROJECT_SOURCE_DIR}/homogenize/coordinates.cpp
                         ${PROJECT_SOURCE_DIR}/homogenize/cosserat_fields.cpp
                 FLAGS ${snapshot_includes} ${snapshot_hdf5_includes} -DGOUGE_VERSION_STRING="fuzz"
                       ${HDF5_C_LIBRARIES}
                 MAX_LEN 4096
                 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/snapshot_seeds)

# params.json as `gouge cosserat` reads it (cosserat/params.cpp: the key schema over the JSON reader),
# with PETSc's headers and library for the solver's error type. The seeds are the JSON reader's.
gouge_fuzz_includes(params_includes Eigen3::Eigen toml11::toml11 nlohmann_json::nlohmann_json)
set(params_petsc)
foreach(dir ${PETSC_INCLUDE_DIRS} ${MPI_CXX_INCLUDE_DIRS})
  list(APPEND params_petsc -isystem ${dir})
endforeach()
gouge_add_fuzzer(params TEST fuzz_params_reader
                 SOURCES ${PROJECT_SOURCE_DIR}/cosserat/params.cpp ${PROJECT_SOURCE_DIR}/cosserat/errors.cpp
                         ${PROJECT_SOURCE_DIR}/common/json_input.cpp ${PROJECT_SOURCE_DIR}/common/json_keys.cpp
                         ${PROJECT_SOURCE_DIR}/common/key_schema.cpp ${PROJECT_SOURCE_DIR}/common/toml_input.cpp
                         ${PROJECT_SOURCE_DIR}/common/toml_keys.cpp ${PROJECT_SOURCE_DIR}/common/input_limits.cpp
                         ${PROJECT_SOURCE_DIR}/common/input_error.cpp
                 FLAGS ${params_includes} ${params_petsc} ${PETSC_LINK_LIBRARIES} ${MPI_CXX_LIBRARIES}
                       -Wno-unused-const-variable  # cosserat/params.cpp: kInf, unused (g++ does not warn)
                 DICT ${CMAKE_CURRENT_SOURCE_DIR}/json.dict
                 SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/json_seeds)
