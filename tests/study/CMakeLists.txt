# gouge study: overrides, study files and their errors, aggregation against hand-computed
# numbers (unit), and the CI study end to end under mpirun -np 2, killed half-way and resumed (e2e).
gouge_add_test(study_unit_test SOURCES study_unit_test.cpp LIBS gouge_study LABELS unit)

add_test(NAME study_mpi_kill_resume
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/study_e2e.sh $<TARGET_FILE:gouge> ${CMAKE_CURRENT_SOURCE_DIR}/ci.toml
                 ${CMAKE_CURRENT_BINARY_DIR}/e2e)
set_tests_properties(study_mpi_kill_resume PROPERTIES LABELS "e2e" TIMEOUT 400)
