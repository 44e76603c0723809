# Tests of sim/: one test file per source file of the library.
grancorr_add_test(test_sim_scene SOURCES test_scene.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_packing SOURCES test_packing.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_cell_list SOURCES test_cell_list.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_contacts SOURCES test_contacts.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_nlgs SOURCES test_nlgs.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_clusters SOURCES test_clusters.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_observables SOURCES test_observables.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_stepper SOURCES test_stepper.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_kinetic_theory SOURCES test_kinetic_theory.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_recorder SOURCES test_recorder.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_checkpoint SOURCES test_checkpoint.cpp LIBS grancorr_sim)
add_dependencies(test_sim_checkpoint grancorr-sim)
grancorr_add_test(test_sim_sweep SOURCES test_sweep.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_invariants SOURCES test_invariants.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_default_time_step SOURCES test_default_time_step.cpp LIBS grancorr_sim)
grancorr_add_test(test_sim_solver_nncg SOURCES test_solver_nncg.cpp LIBS grancorr_sim)

# The tests may use the library's private headers (sim/src: detect/, solve/, …); installed users
# see only sim/include.
foreach(t scene packing cell_list contacts nlgs clusters observables stepper kinetic_theory recorder
          checkpoint sweep invariants default_time_step solver_nncg)
  target_include_directories(test_sim_${t} PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
endforeach()
