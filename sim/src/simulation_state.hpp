#pragma once
// The part of a Simulation (grancorr/sim/stepper.hpp) that is the library's business, not its
// users': the Verlet list, the detection and solver working memory, the step's clusters and
// solver figures, the packing's figures. Behind a pointer in Simulation, so that the public
// header names none of these types; the tests see it through Simulation's accessors.
#include "detect/build_contacts.hpp"
#include "detect/cell_list.hpp"
#include "packing.hpp"
#include "solve/clusters.hpp"
#include "solve/solve_stats.hpp"
#include "solve/solve_step.hpp"

namespace grancorr::sim {

struct SimulationState {
  NeighbourList nl;
  ContactScratch contact_scratch;  // build_contacts' working memory
  Clusters clusters;               // the last step's clusters (solve_step)
  StepSolveWork solve;             // solve_step's working memory
  SolveStats stats;                // the last step's solver figures
  PackingStats packing;
};

}  // namespace grancorr::sim
