# Checks of the repository itself: no word of how it was made, no reference to documents outside it
# (the rules: history_patterns.txt). The self-test plants each rule's example in a scratch tree.
find_program(GOUGE_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME repo_history_words
         COMMAND ${GOUGE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_history_words.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME repo_history_words_self_test
         COMMAND ${GOUGE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_history_words.py --self-test)
set_tests_properties(repo_history_words repo_history_words_self_test PROPERTIES LABELS unit TIMEOUT 60)
