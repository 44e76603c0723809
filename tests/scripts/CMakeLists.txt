# scripts/reproduce.sh: its --help, its syntax, and its whole logic on the --tiny configuration
# (every stage, a few seconds of simulation), a resume that redoes nothing, and the page template's
# placeholder check. The programs come from this build tree (--no-build --bin).
add_test(NAME scripts.reproduce.help COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/reproduce.sh --help)
set_tests_properties(scripts.reproduce.help PROPERTIES PASS_REGULAR_EXPRESSION "--quick.*--paper")
add_test(NAME scripts.reproduce.tiny
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduce.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/reproduce-tiny)
set_tests_properties(scripts.reproduce.tiny PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
