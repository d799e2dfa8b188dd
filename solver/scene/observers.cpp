#include "solver/scene/observers.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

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
    r.diameter_m = b.diameter;
    r.eq_diameter_m = std::cbrt(6.0 * b.volume / M_PI);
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

}  // namespace crush
