#pragma once
// The step's candidate contacts from the Verlet list: the pairs within the alert distance, with
// their frames, effective masses, free velocities, targets (solve/contact_law.hpp) and
// warm-start impulses.
#include <cstdint>
#include <vector>

#include "detect/cell_list.hpp"
#include "grancorr/formats/lees_edwards.hpp"
#include "grancorr/sim/contacts.hpp"
#include "grancorr/sim/grains.hpp"

namespace grancorr::sim {

// Working memory of build_contacts: the geometry of every listed pair (minimum-image separation,
// |d|, gap) and the slots of those within the alert distance. Kept by the caller (the Simulation
// owns one) so that the steps allocate nothing; its contents carry nothing from call to call.
struct ContactScratch {
  std::vector<double> dx, dy, dist, gap;
  std::vector<std::int32_t> close;
};

// Builds the step's contacts from the neighbour list: pairs with gap < alert, their frames,
// effective masses, pre-solve velocities, targets and warm-start impulses. Also returns the
// largest overlap max(0, −g) among all listed pairs.
double build_contacts(const Grains& g, const formats::LeesEdwardsBox& box, const ContactLaw& law, double alert,
                      const NeighbourList& nl, Contacts& out, ContactScratch& scratch);
// The same with a scratch of its own (allocates on every call: tests, one-off uses).
inline double build_contacts(const Grains& g, const formats::LeesEdwardsBox& box, const ContactLaw& law, double alert,
                             const NeighbourList& nl, Contacts& out) {
  ContactScratch scratch;
  return build_contacts(g, box, law, alert, nl, out, scratch);
}

}  // namespace grancorr::sim
