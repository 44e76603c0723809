# Tests of sim/: one test file per source file of the library.
grancorr_add_test(test_sim_scene SOURCES test_scene.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_packing SOURCES test_packing.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_cell_list SOURCES test_cell_list.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_nlgs SOURCES test_nlgs.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_clusters SOURCES test_clusters.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_stepper SOURCES test_stepper.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_kinetic_theory SOURCES test_kinetic_theory.cpp LIBS grancorr_sim)
