# The trajectory reader's fuzzer. The entry is built in every build and replayed on the committed
# corpus by ctest; the libFuzzer target only with -DGRANCORR_FUZZ=ON and clang (docs/testing.md).
add_library(grancorr_fuzz_entry STATIC fuzz_entry.cpp)
target_link_libraries(grancorr_fuzz_entry PUBLIC grancorr_formats)
grancorr_warnings(grancorr_fuzz_entry)

add_executable(fuzz_replay_corpus replay_corpus.cpp)
target_link_libraries(fuzz_replay_corpus PRIVATE grancorr_fuzz_entry)
grancorr_warnings(fuzz_replay_corpus)
add_test(NAME fuzz_corpus_replay COMMAND fuzz_replay_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
# The whole corpus replays in well under a second: a minute means a hang (as hang-swmr-retries.h5 was).
set_tests_properties(fuzz_corpus_replay PROPERTIES TIMEOUT 60)

if(GRANCORR_FUZZ)
  add_executable(fuzz_trajectory fuzz_trajectory.cpp)
  target_link_libraries(fuzz_trajectory PRIVATE grancorr_fuzz_entry)
  target_link_options(fuzz_trajectory PRIVATE -fsanitize=fuzzer)
  grancorr_warnings(fuzz_trajectory)
endif()
