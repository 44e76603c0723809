# Tests of support/: the machinery beneath sim and analyze, tested without either.
grancorr_add_test(test_support SOURCES test_worker_team.cpp test_block_mean.cpp test_block_series.cpp LIBS grancorr_support)
