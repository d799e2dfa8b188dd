// Observers: what the outputs and the validation cases read off a simulation (fragment table, contact
// network per pair, coordination). They read the state; they never change it. No I/O.
#pragma once

#include <cstdint>
#include <vector>

#include "solver/common/types.h"
#include "solver/scene/simulation.h"

namespace crush {

struct FragmentRecord {
  std::int64_t id = 0;
  int generation = 0;
  double volume_m3 = 0.0;
  double diameter_m = 0.0;      // circumscribed d (smallest enclosing sphere of the vertices)
  double eq_diameter_m = 0.0;   // volume-equivalent
  int coordination = 0;         // distinct bodies and walls touching it with a non-zero normal impulse
  Vec3 position = Vec3::Zero(); // centroid (m)
};

// One row per touching pair (grain-grain or wall-grain): the forces of its contact points summed.
struct ContactPairRecord {
  std::int64_t id_a = 0, id_b = 0;  // body ids; walls as kBottomPlate, kTopPlate, kCylinder (negative)
  Vec3 normal = Vec3::UnitZ();      // the pair's common normal, from a to b
  double normal_force_N = 0.0;      // sum of the points' normal impulses / dt
  int generation_a = -1, generation_b = 0;  // -1 for walls
  Vec3 point = Vec3::Zero();        // force-weighted mean contact point (m)
};

std::vector<FragmentRecord> fragment_table(const World& world);
std::vector<ContactPairRecord> contact_pairs(const World& world, bool active_only = true);

// Packing fraction of the grains in the cylinder (needs the cylinder wall and the bottom plate).
// overall = sum V / (pi R^2 H) with H the height of the highest vertex above the bottom plate (the rough
// top surface counts as empty space, so this is a lower bound); bulk = the grain volume below mid-height
// H/2 (grains cut there exactly by the plane split) over pi R^2 H/2, away from the free surface.
struct PackingFraction {
  bool valid = false;           // false: no cylinder, no bottom plate, or no grains
  double overall = 0.0;
  double bulk = 0.0;
  double bed_height_m = 0.0;    // H
  int cut_failures = 0;         // grains straddling H/2 whose split failed (counted by their centroid side)
};
PackingFraction packing_fraction(const World& world);

// Coordination per body index (distinct touching partners with a non-zero normal impulse, walls included).
std::vector<int> coordination_numbers(const World& world);

}  // namespace crush
