#include "reference/contact_cases.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "reference/oracle.h"
#include "solver/common/fnv1a.h"
#include "solver/common/rng.h"
#include "solver/geometry/hull.h"
#include "solver/geometry/mass_properties.h"
#include "solver/geometry/random_grain.h"

namespace crush::ref {

namespace {

namespace tol = contact_case_tol;

// random_grain can return a degenerate hull for very few vertices; a fresh draw is taken this many times.
constexpr int kGrainAttempts = 16;
constexpr double kPi = 3.14159265358979323846;

// sin and cos of a small angle by their Taylor series (|x| < 0.1 here): + and * only, so the same bits on every
// platform (libm's last bits vary, see solver/common/rng.h).
void small_sin_cos(double x, double& s, double& c) {
  s = 0.0;
  c = 0.0;
  double term_s = x, term_c = 1.0;
  for (int k = 0; k < 10; ++k) {
    s += term_s;
    c += term_c;
    term_s *= -x * x / static_cast<double>((2 * k + 2) * (2 * k + 3));
    term_c *= -x * x / static_cast<double>((2 * k + 1) * (2 * k + 2));
  }
}

Quat axis_angle_small(const Vec3& unit_axis, double angle_rad) {
  double s = 0.0, c = 1.0;
  small_sin_cos(0.5 * angle_rad, s, c);
  return Quat(c, s * unit_axis.x(), s * unit_axis.y(), s * unit_axis.z()).normalized();
}

// 45 degrees about a unit axis, from half-angle identities (sqrt only).
Quat rotation_45(const Vec3& unit_axis) {
  const double c = std::sqrt(0.5 * (1.0 + std::sqrt(0.5)));   // cos 22.5 deg
  const double s = std::sqrt(0.5 * (1.0 - std::sqrt(0.5)));   // sin 22.5 deg
  return Quat(c, s * unit_axis.x(), s * unit_axis.y(), s * unit_axis.z());
}

bool make_box(const Vec3& half, ConvexPolyhedron& out) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i)
    corners.emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
  HullResult h = convex_hull(corners);
  if (h.status != GeometryStatus::kOk) return false;
  out = std::move(h.polyhedron);
  return true;
}

// The unit cube of the hard cases and its circumscribed diameter.
bool unit_cube(ConvexPolyhedron& cube, double& d, std::string& message) {
  if (!make_box(Vec3(0.5, 0.5, 0.5), cube)) {
    message = "could not build the unit cube";
    return false;
  }
  d = measure_grain(cube).circumscribed_diameter;
  return true;
}

// Decorrelates the per-case (per-cell) seeds: stream k is seed ^ (kSeedGolden * k).
constexpr std::uint64_t kSeedGolden = 0x9E3779B97F4A7C15ULL;

bool draw_grain(Rng& rng, int vertices, const Vec3& half_axes, ConvexPolyhedron& out) {
  for (int attempt = 0; attempt < kGrainAttempts; ++attempt) {
    HullResult h = random_grain(rng, vertices, half_axes);
    if (h.status == GeometryStatus::kOk) {
      out = std::move(h.polyhedron);
      return true;
    }
  }
  return false;
}

// A lateral offset (x, y uniform in [-half, half)) at height z; x is drawn before y (argument evaluation order
// is unspecified in C++, so the draws are sequenced here).
Vec3 lateral(Rng& rng, double half, double z) {
  const double x = rng.uniform(-half, half);
  const double y = rng.uniform(-half, half);
  return Vec3(x, y, z);
}

double diameter(const ConvexPolyhedron& p) { return measure_grain(p).circumscribed_diameter; }

// B's translation t * u with the oracle's signed gap equal to `target` (within kTargetSlack * scale).
// The signed distance of a convex set is convex along a line, so {t : gap(t) <= target} is one interval that
// contains t = 0 when the centres' overlap is deeper than the target: the crossing for t > 0 is unique and
// Illinois regula falsi on the bracket [0, t_far] finds it (the gap is piecewise linear inside, smooth outside).
// t is the distance of the centroids: at t = 0 they coincide, a point inside both bodies (a grain of few
// vertices need not contain its body-frame origin, the ellipsoid centre).
// `base` is B's translation at t = 0 (for random pairs: B's centroid on A's).
// `allow_shallower`: when even t = 0 is not as deep as the target (a flat grain cannot overlap that deeply), the
// target becomes contact_case_tol::kReachableDepthFraction of the gap at t = 0 and p.depth_reduced is set;
// otherwise that is a search failure.
CaseStatus place_at_gap(ContactPairCase& p, const Vec3& base, const Vec3& u, double target, double scale,
                        double t_far, bool allow_shallower = false) {
  auto gap_at = [&](double t, ContactResult& r) {
    p.pose_b.translation = base + t * u;
    r = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
    return r.gap - target;
  };
  ContactResult ra, rb, rc;
  double a = 0.0, b = t_far;
  double fa = gap_at(a, ra), fb = gap_at(b, rb);
  if (ra.status != ContactStatus::kOk || rb.status != ContactStatus::kOk) return CaseStatus::kOracleFailed;
  if (allow_shallower && !(fa < 0.0) && ra.gap < 0.0 && target < 0.0) {
    const double reachable = tol::kReachableDepthFraction * ra.gap;
    fa = ra.gap - reachable;
    fb += target - reachable;
    target = reachable;
    p.depth_reduced = true;
  }
  if (!(fa < 0.0) || !(fb > 0.0)) return CaseStatus::kSearchFailed;
  int side = 0;
  for (int step = 0; step < tol::kMaxSearchSteps; ++step) {
    double c = (a * fb - b * fa) / (fb - fa);
    if (!(c > a && c < b)) c = 0.5 * (a + b);
    const double fc = gap_at(c, rc);
    if (rc.status != ContactStatus::kOk) return CaseStatus::kOracleFailed;
    if (std::abs(fc) <= tol::kTargetSlack * scale) {
      p.oracle = rc;
      return CaseStatus::kOk;
    }
    if (fc > 0.0) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == +1) fb *= 0.5;
      side = +1;
    }
  }
  return CaseStatus::kSearchFailed;
}

CaseStatus finish_with_oracle(ContactPairCase& p) {
  p.oracle = oracle_contact(p.a, p.pose_a, p.b, p.pose_b);
  return p.oracle.status == ContactStatus::kOk ? CaseStatus::kOk : CaseStatus::kOracleFailed;
}

// B's translation that puts its centroid on A's (A and B rotations already set).
Vec3 centroids_coincide(const ContactPairCase& p) {
  const Vec3 centroid_a = p.pose_a.apply(measure_grain(p.a).mass.centroid);
  const Vec3 centroid_b_offset = p.pose_b.rotation * measure_grain(p.b).mass.centroid;
  return centroid_a - centroid_b_offset;
}

// Random grain pair at a target gap (fraction of A's d, or of B's d when b_scale < 1 for size_ratio).
// allow_shallower: see place_at_gap.
CaseStatus random_pair(Rng& rng, const ContactCaseOptions& opt, double target_fraction, double b_scale,
                       ContactPairCase& p, bool scale_by_b = false, bool allow_shallower = false) {
  if (!draw_grain(rng, opt.vertices, opt.half_axes, p.a)) return CaseStatus::kGrainFailed;
  if (!draw_grain(rng, opt.vertices, b_scale * opt.half_axes, p.b)) return CaseStatus::kGrainFailed;
  p.d = diameter(p.a);
  const double d_b = diameter(p.b);
  p.pose_a.rotation = rng.rotation();
  p.pose_a.translation = Vec3::Zero();
  p.pose_b.rotation = rng.rotation();
  const Vec3 u = rng.unit_vector();
  const double scale = (b_scale < 1.0 || scale_by_b) ? d_b : p.d;
  // Centroids 2 (d_A + d_B) apart: every vertex lies within d of its centroid, so the pair is apart.
  return place_at_gap(p, centroids_coincide(p), u, target_fraction * scale, scale, 2.0 * (p.d + d_b),
                      allow_shallower);
}

// A hard cube case in a local frame (A's pose identity-rotated at the origin), then the whole pair rotated by a
// random rotation so that no method profits from axis alignment.
CaseStatus rotate_pair_and_finish(Rng& rng, ContactPairCase& p) {
  const Quat r = rng.rotation();
  p.pose_a.rotation = r * p.pose_a.rotation;
  p.pose_a.translation = r * p.pose_a.translation;
  p.pose_b.rotation = r * p.pose_b.rotation;
  p.pose_b.translation = r * p.pose_b.translation;
  p.d = diameter(p.a);
  return finish_with_oracle(p);
}

}  // namespace

const char* to_string(CaseStatus s) {
  switch (s) {
    case CaseStatus::kOk: return "ok";
    case CaseStatus::kGrainFailed: return "grain_failed";
    case CaseStatus::kSearchFailed: return "search_failed";
    case CaseStatus::kOracleFailed: return "oracle_failed";
  }
  return "unknown";
}

// ---------------------------------------------------------------- the cases of contact-check
namespace {

// The shapes the hard cases share (built once).
struct CaseShapes {
  ConvexPolyhedron cube;         // unit cube
  ConvexPolyhedron sliver_box;   // 0.5 x 0.5 x sliver_t
  double cube_d = 1.0;           // the cube's circumscribed diameter
  double sliver_t = 0.0;
};

// One pair of a case, drawn from the case's own random stream. `shallow` is pair i of the shallow case (far and
// warm start from it; null for the others).
using PairMaker = CaseStatus (*)(const ContactCaseOptions& opt, const CaseShapes& shapes, Rng& rng,
                                 const ContactPairCase* shallow, ContactPairCase& p);

// Half-diagonal of a unit square: the height of a 45-degree cube's edge above its centre.
const double kH45 = std::sqrt(0.5);

void cube_pair(const CaseShapes& s, ContactPairCase& p) {
  p.a = s.cube;
  p.b = s.cube;
  p.pose_a = Pose{};
  p.pose_b = Pose{};
}

CaseStatus separated_pair(const ContactCaseOptions& opt, const CaseShapes&, Rng& rng, const ContactPairCase*,
                          ContactPairCase& p) {
  return random_pair(rng, opt, tol::kSeparatedGap, 1.0, p);
}
CaseStatus shallow_pair(const ContactCaseOptions& opt, const CaseShapes&, Rng& rng, const ContactPairCase*,
                        ContactPairCase& p) {
  return random_pair(rng, opt, tol::kShallowGap, 1.0, p, false, true);
}
CaseStatus deep_pair(const ContactCaseOptions& opt, const CaseShapes&, Rng& rng, const ContactPairCase*,
                     ContactPairCase& p) {
  return random_pair(rng, opt, tol::kDeepGap, 1.0, p, false, true);
}
// Parallel faces, B on top of A, lateral offset up to 40% of the edge (the overlap stays the minimum push).
CaseStatus face_face_pair(const ContactCaseOptions&, const CaseShapes& s, Rng& rng, const ContactPairCase*,
                          ContactPairCase& p) {
  cube_pair(s, p);
  p.pose_b.translation = lateral(rng, 0.4, 1.0 - tol::kCubeOverlap);
  return rotate_pair_and_finish(rng, p);
}
CaseStatus touching_pair(const ContactCaseOptions&, const CaseShapes& s, Rng& rng, const ContactPairCase*,
                         ContactPairCase& p) {
  cube_pair(s, p);
  p.pose_b.translation = lateral(rng, 0.4, 1.0);
  return rotate_pair_and_finish(rng, p);
}
// A's top edge along x (45 degrees about x), B's bottom edge along y (45 degrees about y): crossing edges.
CaseStatus edge_edge_pair(const ContactCaseOptions&, const CaseShapes& s, Rng& rng, const ContactPairCase*,
                          ContactPairCase& p) {
  cube_pair(s, p);
  p.pose_a.rotation = rotation_45(Vec3::UnitX());
  p.pose_b.rotation = rotation_45(Vec3::UnitY());
  p.pose_b.translation = lateral(rng, 0.2, 2.0 * kH45 - tol::kCubeOverlap);
  return rotate_pair_and_finish(rng, p);
}
// B rotated 45 degrees about x: its bottom edge (along x) pressed into A's top face.
CaseStatus edge_face_pair(const ContactCaseOptions&, const CaseShapes& s, Rng& rng, const ContactPairCase*,
                          ContactPairCase& p) {
  cube_pair(s, p);
  p.pose_b.rotation = rotation_45(Vec3::UnitX());
  p.pose_b.translation = lateral(rng, 0.2, 0.5 + kH45 - tol::kCubeOverlap);
  return rotate_pair_and_finish(rng, p);
}
CaseStatus sliver_pair(const ContactCaseOptions&, const CaseShapes& s, Rng& rng, const ContactPairCase*,
                       ContactPairCase& p) {
  p.a = s.cube;
  p.b = s.sliver_box;
  p.pose_a = Pose{};
  p.pose_b = Pose{};
  p.pose_b.translation = lateral(rng, 0.2, 0.5 + 0.5 * s.sliver_t - tol::kSliverOverlap * s.cube_d);
  return rotate_pair_and_finish(rng, p);
}
CaseStatus size_ratio_pair(const ContactCaseOptions& opt, const CaseShapes&, Rng& rng, const ContactPairCase*,
                           ContactPairCase& p) {
  return random_pair(rng, opt, -tol::kSizeRatioOverlap, 1.0 / tol::kSizeRatio, p, false, true);
}
// The shallow pair translated kFarDistance d from the origin.
CaseStatus far_pair(const ContactCaseOptions&, const CaseShapes&, Rng& rng, const ContactPairCase* shallow,
                    ContactPairCase& p) {
  p = *shallow;
  const Vec3 shift = tol::kFarDistance * p.d * rng.unit_vector();
  p.pose_a.translation += shift;
  p.pose_b.translation += shift;
  return finish_with_oracle(p);
}
// The shallow pair (its poses become the previous step) after one step of motion of B.
CaseStatus warm_pair(const ContactCaseOptions&, const CaseShapes&, Rng& rng, const ContactPairCase* shallow,
                     ContactPairCase& p) {
  p = *shallow;
  p.has_previous = true;
  p.prev_pose_a = p.pose_a;
  p.prev_pose_b = p.pose_b;
  const Vec3 axis = rng.unit_vector();
  p.pose_b.rotation = (axis_angle_small(axis, tol::kWarmRotationDeg * kPi / 180.0) * p.pose_b.rotation).normalized();
  p.pose_b.translation += tol::kWarmTranslation * p.d * rng.unit_vector();
  return finish_with_oracle(p);
}

struct ContactCaseKind {
  const char* name;
  bool absolute_gap_error;   // gap error measured absolutely (touching: the oracle's gap is 0)
  bool from_shallow;         // the pairs derive from the shallow case's
  PairMaker make;
};

// The cases in output order. Case k (from 1) draws from the stream seed ^ (kSeedGolden * k): the order is part of the
// pairs' definition (same seed, same pairs).
constexpr ContactCaseKind kContactCases[] = {
    {"separated", false, false, separated_pair}, {"shallow", false, false, shallow_pair},
    {"deep", false, false, deep_pair},           {"face_face", false, false, face_face_pair},
    {"touching", true, false, touching_pair},    {"edge_edge", false, false, edge_edge_pair},
    {"edge_face", false, false, edge_face_pair}, {"sliver", false, false, sliver_pair},
    {"size_ratio", false, false, size_ratio_pair}, {"far", false, true, far_pair},
    {"warm", false, true, warm_pair},
};

}  // namespace

std::vector<std::string> contact_case_names() {
  std::vector<std::string> names;
  for (const ContactCaseKind& k : kContactCases) names.emplace_back(k.name);
  return names;
}

CaseStatus make_contact_cases(const ContactCaseOptions& opt, std::vector<ContactCaseSet>& out, std::string& message) {
  out.clear();
  CaseShapes shapes;
  if (!unit_cube(shapes.cube, shapes.cube_d, message)) return CaseStatus::kGrainFailed;
  shapes.sliver_t = tol::kSliverThickness * shapes.cube_d;
  if (!make_box(Vec3(0.25, 0.25, 0.5 * shapes.sliver_t), shapes.sliver_box)) {
    message = "could not build the sliver box";
    return CaseStatus::kGrainFailed;
  }
  std::uint64_t case_index = 0;
  std::size_t shallow_index = 0;
  for (const ContactCaseKind& kind : kContactCases) {
    ++case_index;
    Rng rng(opt.seed ^ (kSeedGolden * case_index));
    ContactCaseSet set;
    set.name = kind.name;
    set.absolute_gap_error = kind.absolute_gap_error;
    for (int i = 0; i < opt.pairs; ++i) {
      ContactPairCase p;
      const ContactPairCase* shallow =
          kind.from_shallow ? &out[shallow_index].pairs[static_cast<std::size_t>(i)] : nullptr;
      const CaseStatus s = kind.make(opt, shapes, rng, shallow, p);
      if (s != CaseStatus::kOk) {
        std::ostringstream why;
        why << "case " << kind.name << ", pair " << i << ": " << to_string(s);
        message = why.str();
        return s;
      }
      set.reduced_depth_pairs += p.depth_reduced ? 1 : 0;
      set.pairs.push_back(std::move(p));
    }
    if (set.name == "shallow") shallow_index = out.size();
    out.push_back(std::move(set));
  }
  return CaseStatus::kOk;
}

namespace {
void hash_pose(Fnv1a64& h, const Pose& p) {
  for (int k = 0; k < 4; ++k) h.add_double(p.rotation.coeffs()[k]);
  for (int k = 0; k < 3; ++k) h.add_double(p.translation[k]);
}
}  // namespace

std::uint64_t pair_geometry_hash(const std::vector<ContactCaseSet>& cases) {
  Fnv1a64 h;
  for (const ContactCaseSet& c : cases)
    for (const ContactPairCase& p : c.pairs) {
      for (const Vec3& v : p.a.vertices())
        for (int k = 0; k < 3; ++k) h.add_double(v[k]);
      for (const Vec3& v : p.b.vertices())
        for (int k = 0; k < 3; ++k) h.add_double(v[k]);
      hash_pose(h, p.pose_a);
      hash_pose(h, p.pose_b);
      h.add_double(p.oracle.gap);
      for (int k = 0; k < 3; ++k) h.add_double(p.oracle.normal[k]);
    }
  return h.value();
}

// ---------------------------------------------------------------- stability sweeps

namespace {

namespace stol = stability_tol;

// Sweep values (log spaced; size_ratio in half-decades, 10^(k/2) to 17 digits).
const std::vector<double> kDepthValues = {1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 0.3};
const std::vector<double> kAngleValues = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9};
const std::vector<double> kSliverValues = {1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6};
const std::vector<double> kRatioValues = {1.0,    3.1622776601683795, 10.0,   31.622776601683793, 100.0,
                                          316.22776601683796, 1000.0, 3162.2776601683795, 1e4};
const std::vector<double> kDistanceValues = {1.0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6};

bool covered_by_target(double overlap) { return overlap >= stol::kTargetOverlap * (1.0 - stol::kNominalSlack); }

// A unit vector in the xy plane (a tilt axis inside a cube's top face), from a random unit vector.
Vec3 in_face_axis(Rng& rng) {
  Vec3 v = rng.unit_vector();
  v.z() = 0.0;
  const double n = v.norm();
  return n > 0.0 ? Vec3(v / n) : Vec3(Vec3::UnitX());
}

// What a sweep's pair maker sees besides its stream: the unit cube and the overlap-1% random pairs that
// origin_distance translates.
struct SweepShapes {
  ConvexPolyhedron cube;
  double cube_d = 1.0;
  ContactCaseSet base;
};

// Pair i of the cell with sweep value v and nominal overlap `overlap` (fraction of the cell's d).
using SweepPairMaker = CaseStatus (*)(const ContactCaseOptions& opt, const SweepShapes& shapes, Rng& rng, double v,
                                      double overlap, int i, ContactPairCase& p);

// A flat grain of few vertices may not reach the deepest overlaps even with coincident centroids (no bracket): a
// fresh pair is drawn then. The cell holds the pairs that can overlap that much.
CaseStatus overlap_depth_pair(const ContactCaseOptions& opt, const SweepShapes&, Rng& rng, double v, double,
                              int, ContactPairCase& p) {
  CaseStatus s = random_pair(rng, opt, -v, 1.0, p);
  for (int attempt = 1; s == CaseStatus::kSearchFailed && attempt < stol::kPairAttempts; ++attempt)
    s = random_pair(rng, opt, -v, 1.0, p);
  return s;
}
CaseStatus face_angle_pair(const ContactCaseOptions&, const SweepShapes& sh, Rng& rng, double v, double, int,
                           ContactPairCase& p) {
  p.a = sh.cube;
  p.b = sh.cube;
  p.pose_a = Pose{};
  p.pose_b = Pose{};
  p.pose_b.rotation = axis_angle_small(in_face_axis(rng), v);
  const Vec3 start = lateral(rng, stol::kCubeLateral, 0.0);
  const CaseStatus s =
      place_at_gap(p, start, Vec3::UnitZ(), -stol::kSweepOverlap * sh.cube_d, sh.cube_d, 4.0 * sh.cube_d);
  return s == CaseStatus::kOk ? rotate_pair_and_finish(rng, p) : s;
}
CaseStatus sliver_thickness_pair(const ContactCaseOptions&, const SweepShapes& sh, Rng& rng, double v,
                                 double overlap, int, ContactPairCase& p) {
  const double t = v * sh.cube_d;
  ConvexPolyhedron sliver;
  if (!make_box(Vec3(0.25, 0.25, 0.5 * t), sliver)) return CaseStatus::kGrainFailed;
  p.a = sh.cube;
  p.b = std::move(sliver);
  p.pose_a = Pose{};
  p.pose_b = Pose{};
  p.pose_b.translation = lateral(rng, stol::kSliverLateral, 0.5 + 0.5 * t - overlap * sh.cube_d);
  return rotate_pair_and_finish(rng, p);
}
CaseStatus size_ratio_sweep_pair(const ContactCaseOptions& opt, const SweepShapes&, Rng& rng, double v, double,
                                 int, ContactPairCase& p) {
  CaseStatus s = random_pair(rng, opt, -stol::kSweepOverlap, 1.0 / v, p, true);
  for (int attempt = 1; s == CaseStatus::kSearchFailed && attempt < stol::kPairAttempts; ++attempt)
    s = random_pair(rng, opt, -stol::kSweepOverlap, 1.0 / v, p, true);
  p.d = diameter(p.b);
  return s;
}
CaseStatus origin_distance_pair(const ContactCaseOptions&, const SweepShapes& sh, Rng& rng, double v, double,
                                int i, ContactPairCase& p) {
  p = sh.base.pairs[static_cast<std::size_t>(i)];
  const Vec3 shift = v * p.d * rng.unit_vector();
  p.pose_a.translation += shift;
  p.pose_b.translation += shift;
  return finish_with_oracle(p);
}

double sweep_overlap(double) { return stol::kSweepOverlap; }
double overlap_is_value(double v) { return v; }
double sliver_overlap(double v) { return v * stol::kSliverOverlapRatio; }

struct SweepKind {
  const char* name;
  const char* unit;
  const char* setup;
  const std::vector<double>* values;
  double (*overlap)(double value);   // nominal overlap of a cell, fraction of the cell's d
  SweepPairMaker make;
};

// The sweeps in output order. Sweep k (from 0), cell c draws from seed ^ (kSeedGolden * (0x100 * (k + 1) + c)): the
// order is part of the pairs' definition.
const SweepKind kSweeps[] = {
    {"overlap_depth", "overlap / d", "random grains, overlap = value * d (d = circumscribed diameter of A)",
     &kDepthValues, overlap_is_value, overlap_depth_pair},
    {"face_angle", "rad",
     "two unit cubes, B's bottom face tilted by value against A's top face (random in-face axis), lateral offset "
     "up to 0.4, overlap 1% of d, pair randomly rotated",
     &kAngleValues, sweep_overlap, face_angle_pair},
    {"sliver_thickness", "thickness / d",
     "0.5 x 0.5 x t box face-down on a unit cube (d = cube's diameter), t = value * d, overlap 10% of t, lateral "
     "offset up to 0.2, pair randomly rotated",
     &kSliverValues, sliver_overlap, sliver_thickness_pair},
    {"size_ratio", "d_A / d_B (nominal)",
     "random grains, B's half-axes divided by value, overlap 1% of B's d; errors and floors scaled by B's d",
     &kRatioValues, sweep_overlap, size_ratio_sweep_pair},
    {"origin_distance", "distance / d",
     "random grains at overlap 1% of d, both translated value * d from the origin (random direction)",
     &kDistanceValues, sweep_overlap, origin_distance_pair},
};

}  // namespace

std::vector<std::string> stability_sweep_names() {
  std::vector<std::string> names;
  for (const SweepKind& k : kSweeps) names.emplace_back(k.name);
  return names;
}

CaseStatus make_stability_sweeps(const ContactCaseOptions& opt, std::vector<StabilitySweep>& out,
                                 std::string& message) {
  out.clear();
  SweepShapes shapes;
  if (!unit_cube(shapes.cube, shapes.cube_d, message)) return CaseStatus::kGrainFailed;
  const std::uint64_t sweep_stride = 0x100;   // cell seeds: seed ^ kSeedGolden * (sweep_stride * (sweep+1) + cell)

  // The overlap-1% random pairs that origin_distance translates (built once, then shifted per cell).
  shapes.base.name = "base";
  {
    Rng rng(opt.seed ^ (kSeedGolden * (sweep_stride * 6)));
    for (int i = 0; i < opt.pairs; ++i) {
      ContactPairCase p;
      const CaseStatus s = random_pair(rng, opt, -stol::kSweepOverlap, 1.0, p);
      if (s != CaseStatus::kOk) {
        std::ostringstream why;
        why << "sweep origin_distance, base pair " << i << ": " << to_string(s);
        message = why.str();
        return s;
      }
      shapes.base.pairs.push_back(std::move(p));
    }
  }

  std::uint64_t si = 0;
  for (const SweepKind& kind : kSweeps) {
    StabilitySweep sw;
    sw.name = kind.name;
    sw.unit = kind.unit;
    sw.setup = kind.setup;
    sw.values = *kind.values;
    for (std::size_t ci = 0; ci < sw.values.size(); ++ci) {
      const double v = sw.values[ci];
      const double overlap = kind.overlap(v);
      sw.overlap.push_back(overlap);
      sw.target.push_back(covered_by_target(overlap));

      Rng rng(opt.seed ^ (kSeedGolden * (sweep_stride * (si + 1) + ci)));
      ContactCaseSet cell;
      std::ostringstream cell_name;
      cell_name << sw.name << "=" << v;
      cell.name = cell_name.str();
      for (int i = 0; i < opt.pairs; ++i) {
        ContactPairCase p;
        const CaseStatus s = kind.make(opt, shapes, rng, v, overlap, i, p);
        if (s != CaseStatus::kOk) {
          std::ostringstream why;
          why << "sweep " << cell.name << ", pair " << i << ": " << to_string(s);
          message = why.str();
          return s;
        }
        cell.pairs.push_back(std::move(p));
      }
      sw.cells.push_back(std::move(cell));
    }
    out.push_back(std::move(sw));
    ++si;
  }
  return CaseStatus::kOk;
}

void add_previous_steps(std::vector<StabilitySweep>& sweeps, std::uint64_t seed) {
  Rng rng(seed ^ (kSeedGolden * 0x7777));
  for (StabilitySweep& sw : sweeps)
    for (ContactCaseSet& cell : sw.cells)
      for (ContactPairCase& p : cell.pairs) {
        p.has_previous = true;
        p.prev_pose_a = p.pose_a;
        p.prev_pose_b = p.pose_b;
        const Vec3 axis = rng.unit_vector();
        p.prev_pose_b.rotation =
            (axis_angle_small(axis, -tol::kWarmRotationDeg * kPi / 180.0) * p.pose_b.rotation).normalized();
        p.prev_pose_b.translation += tol::kWarmTranslation * p.d * rng.unit_vector();
      }
}

// ---------------------------------------------------------------- evaluation against the oracle

std::optional<double> percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  rank = std::clamp<std::size_t>(rank, 1, v.size());
  return v[rank - 1];
}

PairComparison compare_with_oracle(const ContactPairCase& p, bool absolute_gap_error, const ContactResult& r) {
  PairComparison c;
  c.status_ok = r.status == ContactStatus::kOk;
  if (!c.status_ok) {
    c.failure = crush::to_string(r.status);
    return c;
  }
  c.points = r.point_count;
  const bool gap_measured = std::isfinite(r.gap);
  if (gap_measured || r.point_count > 0)
    c.normal_err = std::atan2(r.normal.cross(p.oracle.normal).norm(), r.normal.dot(p.oracle.normal));
  if (gap_measured) {
    const double diff = std::abs(r.gap - p.oracle.gap);
    c.gap_err = absolute_gap_error ? diff / p.d : diff / std::max(std::abs(p.oracle.gap), tol::kGapErrorFloor * p.d);
  }
  c.missed_overlap = p.oracle.gap < -tol::kOverlapFloor * p.d && r.gap > 0.0;
  if (c.missed_overlap)
    c.failure = "missed_overlap";
  else if (c.normal_err && *c.normal_err > tol::kNormalOff)
    c.failure = "normal_off";
  else if (c.gap_err && *c.gap_err > tol::kGapOff)
    c.failure = "gap_off";
  return c;
}

MethodRun run_method(const ref::ContactMethod& method, const ContactCaseSet& set, int repeats) {
  using clock = std::chrono::steady_clock;
  const std::size_t n = set.pairs.size();
  std::vector<std::unique_ptr<ref::PreparedShape>> prep_a, prep_b;
  for (const ContactPairCase& p : set.pairs) {
    prep_a.push_back(method.prepare(p.a));
    prep_b.push_back(method.prepare(p.b));
  }
  std::vector<std::vector<double>> ns(n);
  MethodRun run;
  run.results.resize(n);
  for (int rep = 0; rep < repeats; ++rep)
    for (std::size_t i = 0; i < n; ++i) {
      const ContactPairCase& p = set.pairs[i];
      std::unique_ptr<ref::PairCache> cache;
      if (p.has_previous) {
        cache = method.make_cache();
        if (cache) method.query(*prep_a[i], p.prev_pose_a, *prep_b[i], p.prev_pose_b, cache.get());
      }
      const auto t0 = clock::now();
      const ContactResult r = method.query(*prep_a[i], p.pose_a, *prep_b[i], p.pose_b, cache.get());
      const auto t1 = clock::now();
      ns[i].push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
      run.results[i] = r;
    }
  for (std::size_t i = 0; i < n; ++i) run.ns.push_back(ns[i].empty() ? 0.0 : *percentile(ns[i], 0.5));
  return run;
}

// ---------------------------------------------------------------- the common plane's knobs

namespace {

// The common plane behind the reference interface with its options set (cf. reference/common_plane_method.cpp,
// which always runs the defaults).
class KnobShape final : public ref::PreparedShape {
 public:
  explicit KnobShape(const ConvexPolyhedron& s) : PreparedShape(s) {}
};

class CommonPlaneKnobMethod final : public ref::ContactMethod {
 public:
  CommonPlaneKnobMethod(std::string name, const CommonPlaneOptions& options, bool use_warm_start)
      : name_(std::move(name)), options_(options), use_warm_start_(use_warm_start) {}
  std::string name() const override { return name_; }
  bool has_manifold() const override { return options_.manifold; }
  std::unique_ptr<ref::PreparedShape> prepare(const ConvexPolyhedron& body_shape) const override {
    return std::make_unique<KnobShape>(body_shape);
  }
  std::unique_ptr<ref::PairCache> make_cache() const override {
    return std::make_unique<ref::CommonPlanePairCache>();
  }
  ContactResult query(const ref::PreparedShape& a, const Pose& pose_a, const ref::PreparedShape& b,
                      const Pose& pose_b, ref::PairCache* cache) const override {
    if (!ref::detail::pose_is_finite(pose_a) || !ref::detail::pose_is_finite(pose_b)) {
      ContactResult r;
      r.status = ContactStatus::kInvalidInput;
      return r;
    }
    auto* cp = dynamic_cast<ref::CommonPlanePairCache*>(cache);
    CommonPlaneOptions o = options_;
    o.warm_start = use_warm_start_ && cp != nullptr;
    return ref::detail::checked(
        common_plane_contact(a.shape(), pose_a, b.shape(), pose_b, o, cp ? &cp->cache : nullptr), false);
  }

 private:
  std::string name_;
  CommonPlaneOptions options_;
  bool use_warm_start_;
};

constexpr const char* kKnobPrefix = "common_plane[";

}  // namespace

std::vector<std::string> common_plane_knob_names() {
  return {"common_plane[tol=1e-1]", "common_plane[tol=1e-2]", "common_plane[tol=1e-3]", "common_plane[tol=1e-4]",
          "common_plane[tol=1e-6]", "common_plane[tol=1e-8]", "common_plane[cold]",     "common_plane[no_manifold]"};
}

std::unique_ptr<ref::ContactMethod> make_method(const std::string& name) {
  if (auto m = ref::make_contact_method(name)) return m;
  const std::string prefix = kKnobPrefix;
  if (name.size() <= prefix.size() + 1 || name.compare(0, prefix.size(), prefix) != 0 || name.back() != ']')
    return nullptr;
  const std::string knob = name.substr(prefix.size(), name.size() - prefix.size() - 1);
  CommonPlaneOptions o;
  if (knob == "cold") return std::make_unique<CommonPlaneKnobMethod>(name, o, false);
  if (knob == "no_manifold") {
    o.manifold = false;
    return std::make_unique<CommonPlaneKnobMethod>(name, o, true);
  }
  const std::string tol_key = "tol=";
  if (knob.compare(0, tol_key.size(), tol_key) == 0) {
    const std::string text = knob.substr(tol_key.size());
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x) || !(x > 0.0)) return nullptr;
    o.tolerance = x;
    o.gjk_tolerance = x;
    return std::make_unique<CommonPlaneKnobMethod>(name, o, true);
  }
  return nullptr;
}

}  // namespace crush::ref
