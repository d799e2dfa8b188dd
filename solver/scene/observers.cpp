#include "solver/scene/observers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "solver/common/constants.h"
#include "solver/geometry/enclosing_sphere.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/plane_split.h"

namespace crush {

std::vector<int> coordination_numbers(const World& world) {
  const std::size_t n = world.bodies().size();
  std::vector<std::set<std::int64_t>> partners(n);
  for (const Contact& c : world.contacts()) {
    if (!(c.impulse.x() > 0.0)) continue;
    partners[static_cast<std::size_t>(c.b)].insert(c.id_a);
    if (!is_wall(c.a)) partners[static_cast<std::size_t>(c.a)].insert(c.id_b);
  }
  std::vector<int> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = static_cast<int>(partners[i].size());
  return z;
}

std::vector<FragmentRecord> fragment_table(const World& world) {
  const std::vector<int> z = coordination_numbers(world);
  std::vector<FragmentRecord> out;
  out.reserve(world.bodies().size());
  for (std::size_t i = 0; i < world.bodies().size(); ++i) {
    const Body& b = world.bodies()[i];
    FragmentRecord r;
    r.id = b.id;
    r.generation = b.generation;
    r.volume_m3 = b.volume;
    r.diameter_m = circumscribed_diameter(b.shape->vertices(), b.diameter);
    r.eq_diameter_m = std::cbrt(6.0 * b.volume / kPi);
    r.coordination = z[i];
    r.position = b.pose.translation;
    out.push_back(r);
  }
  return out;
}

std::vector<ContactPairRecord> contact_pairs(const World& world, bool active_only) {
  const double dt = world.params().dt;
  std::map<std::pair<std::int64_t, std::int64_t>, ContactPairRecord> pairs;
  std::map<std::pair<std::int64_t, std::int64_t>, double> weight;
  for (const Contact& c : world.contacts()) {
    if (active_only && !(c.impulse.x() > 0.0)) continue;
    const auto key = std::make_pair(c.id_a, c.id_b);
    auto it = pairs.find(key);
    if (it == pairs.end()) {
      ContactPairRecord r;
      r.id_a = c.id_a;
      r.id_b = c.id_b;
      r.normal = c.normal();
      r.generation_a = is_wall(c.a) ? -1 : world.bodies()[static_cast<std::size_t>(c.a)].generation;
      r.generation_b = world.bodies()[static_cast<std::size_t>(c.b)].generation;
      r.point = Vec3::Zero();
      it = pairs.emplace(key, r).first;
      weight[key] = 0.0;
    }
    const double fn = c.impulse.x() / dt;
    it->second.normal_force_N += fn;
    it->second.point += std::max(fn, 0.0) * c.point;
    weight[key] += std::max(fn, 0.0);
  }
  std::vector<ContactPairRecord> out;
  out.reserve(pairs.size());
  for (auto& [key, r] : pairs) {
    const double w = weight[key];
    if (w > 0.0) r.point /= w;
    out.push_back(r);
  }
  return out;
}

PackingFraction packing_fraction(const World& world) {
  PackingFraction out;
  const WallParams& walls = world.walls();
  if (!walls.cylinder || !walls.bottom_plate || world.bodies().empty()) return out;
  double top = -std::numeric_limits<double>::infinity(), total = 0.0;
  for (const Body& b : world.bodies()) {
    const Mat3 r = b.rotation();
    for (const Vec3& v : b.shape->vertices()) top = std::max(top, (r * v + b.pose.translation).z());
    total += b.volume;
  }
  const double h = top - walls.bottom_z;
  if (!(h > 0.0)) return out;
  const double area = kPi * walls.cylinder_radius * walls.cylinder_radius;
  const double cut_z = walls.bottom_z + 0.5 * h;
  double below = 0.0;
  for (const Body& b : world.bodies()) {
    const Mat3 r = b.rotation();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Vec3& v : b.shape->vertices()) {
      const double z = (r * v + b.pose.translation).z();
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
    if (hi <= cut_z) {
      below += b.volume;
    } else if (lo < cut_z) {
      // The plane z = cut_z in the body frame: normal R^T e_z through R^T (p - t).
      const Vec3 n_body = r.transpose() * Vec3::UnitZ();
      const Vec3 p_body = r.transpose() * (Vec3(b.pose.translation.x(), b.pose.translation.y(), cut_z) - b.pose.translation);
      const SplitResult sr = split_by_plane(*b.shape, n_body, p_body);
      if (sr.status == SplitStatus::kOk) {
        below += compute_mass_properties(sr.below).volume;
      } else {
        ++out.cut_failures;
        if (b.pose.translation.z() < cut_z) below += b.volume;
      }
    }
  }
  out.valid = true;
  out.bed_height_m = h;
  out.overall = total / (area * h);
  out.bulk = below / (area * 0.5 * h);
  return out;
}

}  // namespace crush
