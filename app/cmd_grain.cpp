// crushbench grain: generate one random grain and print its exact mass properties and shape measures.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/random_grain.h"

namespace {

struct GrainOptions {
  int vertices = 30;
  std::uint64_t seed = 1;
  std::vector<double> half_axes{1.0, 0.9, 0.85};
  bool json = false;
};

nlohmann::json to_json(const crush::Vec3& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json to_json(const crush::Mat3& m) {
  return {{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
}

int run_grain(const GrainOptions& o) {
  using namespace crush;
  if (o.half_axes.size() != 3) throw app::UsageError("--half-axes needs three values a,b,c");
  const Vec3 axes(o.half_axes[0], o.half_axes[1], o.half_axes[2]);
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(axes[k]) || !(axes[k] > 0.0)) {
      std::ostringstream msg;
      msg << "--half-axes value " << o.half_axes[static_cast<std::size_t>(k)] << " must be a positive finite number";
      throw app::UsageError(msg.str());
    }
  const HullResult hull = random_grain(o.vertices, o.seed, axes);
  if (hull.status != GeometryStatus::kOk)
    throw app::UsageError(std::string("could not build the grain: ") + to_string(hull.status));
  const ConvexPolyhedron& p = hull.polyhedron;
  const GrainMeasures g = measure_grain(p);

  if (o.json) {
    nlohmann::json j;
    j["vertices_requested"] = o.vertices;
    j["seed"] = o.seed;
    j["half_axes"] = to_json(axes);
    j["units"] = "lengths in the units of --half-axes; unit density";
    j["vertices"] = p.vertex_count();
    j["faces"] = p.face_count();
    j["edges"] = p.edge_count();
    j["volume"] = g.mass.volume;
    j["centre_of_mass"] = to_json(g.mass.centroid);
    j["inertia_tensor"] = to_json(g.mass.inertia);
    j["principal_moments"] = to_json(g.mass.principal_moments);
    j["principal_axes"] = to_json(g.mass.principal_axes);
    j["principal_extents"] = to_json(g.extents);
    j["circumscribed_diameter"] = g.circumscribed_diameter;
    j["centroid_diameter"] = g.centroid_diameter;
    j["volume_equivalent_diameter"] = g.volume_equivalent_diameter;
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return app::kExitOk;
  }
  std::cout << std::setprecision(10);
  std::cout << "grain: " << p.vertex_count() << " vertices, " << p.face_count() << " faces, " << p.edge_count()
            << " edges (seed " << o.seed << ", half-axes " << axes.transpose() << ", unit density)\n";
  std::cout << "volume                      " << g.mass.volume << "\n";
  std::cout << "centre of mass              " << g.mass.centroid.transpose() << "\n";
  std::cout << "inertia tensor (about CoM)  " << g.mass.inertia.row(0) << "\n"
            << "                            " << g.mass.inertia.row(1) << "\n"
            << "                            " << g.mass.inertia.row(2) << "\n";
  std::cout << "principal moments I1>=I2>=I3 " << g.mass.principal_moments.transpose() << "\n";
  std::cout << "principal extents a<=b<=c   " << g.extents.transpose() << "\n";
  std::cout << "circumscribed diameter d    " << g.circumscribed_diameter << " (smallest enclosing sphere)\n";
  std::cout << "2 max |vertex - centroid|   " << g.centroid_diameter << "\n";
  std::cout << "volume-equivalent diameter  " << g.volume_equivalent_diameter << "\n";
  return app::kExitOk;
}

const bool registered = crush::app::register_command(
    {"grain", "Generate a random polyhedral grain and print its exact mass properties", [](CLI::App& sub) {
       auto o = std::make_shared<GrainOptions>();
       sub.add_option("--vertices", o->vertices, "number of points on the ellipsoid (>= 4)")
           ->check(CLI::Range(4, 100000));
       sub.add_option("--seed", o->seed, "random seed")->check(crush::app::seed_range());
       sub.add_option("--half-axes", o->half_axes, "ellipsoid half-axes a,b,c")->delimiter(',')->expected(3);
       sub.add_flag("--json", o->json, "print JSON");
       return [o]() { return run_grain(*o); };
     }});

}  // namespace
