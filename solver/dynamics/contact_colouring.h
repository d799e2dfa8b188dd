// A colouring of the body-conflict graph of a body-form friction-contact problem (friction_contact.h),
// for the parallel Gauss-Seidel sweeps of SweepOrder::kColoured: two contacts conflict when they share a
// body (a fixed wall, body -1, is no body); the contacts of one colour touch pairwise disjoint bodies, so
// their local solves are independent (each reads and writes only the velocities of its own bodies) and run
// on threads in any order with the same bits.
//
// A body with very many contacts (the top plate of a bed, the plate under a single grain) would need a
// colour for each of them, and every colour costs a barrier: the contacts of such hub bodies (more than
// kColouringHubDegree contacts) go instead to a serial overflow set, processed by one thread in contact
// order, as Box2D v3 does with its overflow constraints. The colouring is computed serially and greedily
// over the contact order (first colour free on both bodies), so it depends only on the problem.
#pragma once

#include <vector>

#include "solver/dynamics/friction_contact.h"

namespace crush {

// A body with more contacts than this is a hub: its contacts are solved serially (overflow set) instead of
// coloured. Why 64: every other body then has at most 64 contacts, so greedy colouring needs at most
// 2 x 64 - 1 colours (a contact conflicts with at most 63 others on each of its two bodies), in practice
// about the largest grain degree (measured on the exported beds of data/fclib/: see
// benchmarks/results/vm/coloured_gs/README.md); a grain of our packings has 8-40 contact points (several
// per face contact), so no grain is a hub, while the plates of the beds (hundreds of points) are.
constexpr int kColouringHubDegree = 64;

struct ContactColouring {
  // The coloured contacts, colour by colour, each colour in increasing contact index:
  // colour k is order[colour_start[k] .. colour_start[k+1]).
  std::vector<int> order;
  std::vector<int> colour_start;   // colours() + 1 entries ({0} when there is no coloured contact)
  // The contacts of hub bodies, in increasing contact index (solved serially).
  std::vector<int> overflow;
  // Per body: its hub flag (more than hub_degree contacts).
  std::vector<char> hub;

  int colours() const { return static_cast<int>(colour_start.size()) - 1; }
  int colour_size(int k) const {
    return colour_start[static_cast<std::size_t>(k) + 1] - colour_start[static_cast<std::size_t>(k)];
  }
};

// Colours the contacts of `form` (problem with `contacts` contacts; form.body must have that many
// entries with valid bodies, as validate() checks). hub_degree: see kColouringHubDegree (a value < 1 puts
// every contact on a dynamic body into the overflow set).
ContactColouring colour_contacts(const BodyForm& form, int contacts, int hub_degree = kColouringHubDegree);

}  // namespace crush
