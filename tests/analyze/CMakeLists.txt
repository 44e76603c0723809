# Tests of analyze/: one grancorr_add_test block per concept (each helper adds its own block).
