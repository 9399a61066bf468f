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

gouge_cosserat_test(test_cosserat_unit SOURCES test_material.cpp test_newton.cpp test_band_fit.cpp
                    test_input.cpp LABELS unit)
gouge_cosserat_test(test_cosserat_physics SOURCES test_elastic.cpp test_plastic.cpp test_band.cpp
                    LABELS physics)
gouge_cosserat_test(test_cosserat_stability SOURCES test_stability.cpp LABELS stability)
# The mu(I) law: its fit (homogenize/), the rate-dependent return map and the layer.
gouge_cosserat_test(test_cosserat_rate_law SOURCES test_rate_law.cpp LABELS physics)
target_link_libraries(test_cosserat_rate_law PRIVATE gouge_homogenize)
# Sliding and rolling as two mechanisms.
gouge_cosserat_test(test_cosserat_two_mechanism SOURCES test_two_mechanism.cpp LABELS physics)

# The same problem on 1 and 2 MPI ranks (relative agreement 1e-10).
add_executable(test_cosserat_mpi test_mpi.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
target_link_libraries(test_cosserat_mpi PRIVATE gouge_cosserat GTest::gtest gouge_flags)
add_test(NAME cosserat_mpi_two_ranks
         COMMAND mpiexec --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:test_cosserat_mpi>)
set_tests_properties(cosserat_mpi_two_ranks PROPERTIES LABELS "physics" TIMEOUT 120)

# `gouge cosserat` end to end through the gouge binary.
add_test(NAME cosserat_cli_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/e2e_cli.sh $<TARGET_FILE:gouge>
                 ${PROJECT_SOURCE_DIR}/data/cosserat ${CMAKE_CURRENT_BINARY_DIR}/e2e)
set_tests_properties(cosserat_cli_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 120)
