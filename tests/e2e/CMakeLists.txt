# End to end: a tiny DEM run, then `gouge compare` (homogenize, Cosserat layer, side by side).
add_test(NAME compare_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/compare_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/compare_work)
set_tests_properties(compare_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 600)
