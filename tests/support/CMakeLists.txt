# Tests of support/: the machinery beneath sim and analyze, tested without either.
grancorr_add_test(test_support SOURCES test_worker_team.cpp LIBS grancorr_support)
