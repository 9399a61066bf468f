# The manual (docs/): its generated reference pages are what the binary prints and list every key,
# command and option, and it builds with Sphinx with warnings as errors. Label docs.
add_test(NAME docs_reference_current
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/docs_reference.sh --check $<TARGET_FILE:gouge>)
set_tests_properties(docs_reference_current PROPERTIES LABELS docs TIMEOUT 60)

add_test(NAME docs_reference_complete
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_generated.py $<TARGET_FILE:gouge>)
set_tests_properties(docs_reference_complete PROPERTIES LABELS docs TIMEOUT 60)

add_test(NAME docs_manual_builds
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build_manual.sh ${CMAKE_CURRENT_BINARY_DIR}/html)
set_tests_properties(docs_manual_builds PROPERTIES LABELS docs TIMEOUT 300 SKIP_RETURN_CODE 77)
