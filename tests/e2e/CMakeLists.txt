# End to end: a tiny DEM run, then `gouge compare` (homogenize, Cosserat layer, side by side).
add_test(NAME compare_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/compare_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/compare_work)
set_tests_properties(compare_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 600)

# `gouge pipeline` on the tiny scene: the report and the summary are written and well formed.
add_test(NAME pipeline_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/pipeline_work)
set_tests_properties(pipeline_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 600)
# `gouge bench accuracy`: two axes of three points on the tiny scene.
add_test(NAME accuracy_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/accuracy_work)
set_tests_properties(accuracy_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 600)
# `gouge bench throughput`: the tiny scene on 1 and 2 threads, bit-identical, the report's lines.
add_test(NAME throughput_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/throughput_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/throughput_work)
set_tests_properties(throughput_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 300)
# `gouge steady` on a stage of a tiny run gives the run summary's mu_ss line; bad tables exit 2.
add_test(NAME steady_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/steady_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/steady_work)
set_tests_properties(steady_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 300)
# `gouge cosserat` on the params.json that `gouge homogenize` wrote for a tiny run, 1 and 2 ranks.
add_test(NAME homogenize_cosserat_end_to_end
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/homogenize_cosserat_e2e.sh $<TARGET_FILE:gouge> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/homogenize_cosserat_work)
set_tests_properties(homogenize_cosserat_end_to_end PROPERTIES LABELS "e2e" TIMEOUT 600)
