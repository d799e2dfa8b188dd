// The contract every registered breakage rule keeps, run over the registry (breakage_rule_names()): a rule
// added to solver/breakage/rule_list.inc is tested here without a test of its own. Each decision goes
// through fragment_grain (fragmentation.h), the path the simulation takes, so binary and multi-fragment
// rules are held to the same invariants:
//   - it builds from the Table I parameters and its declared defaults, under its registered name;
//   - an unloaded (or barely loaded) grain does not break; a rule that can break (RuleRegistration::
//     can_break) breaks under a large enough load, one that cannot never does;
//   - a split conserves volume and mass to 1e-12 relative; every fragment is convex (every vertex inside
//     every face plane) and non-degenerate (volume above the sliver limit), of the parent's generation + 1;
//   - momentum as documented (grain_split.h): kParent gives each fragment the parent's v and omega (linear
//     momentum conserved), kRigidConsistent conserves linear and angular momentum;
//   - min_volume is respected: a limit above the smallest fragment refuses the event by name;
//   - same seed, same bits (decision, fragments, draws);
//   - every status it reports has a name.
// The scene-level part (max_generation, the runaway guard, a run's determinism) is in
// tests/scene/rule_contract_run_test.cpp.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "breakage_test_shapes.h"
#include "solver/breakage/breakage_rule.h"
#include "solver/breakage/breakage_tolerances.h"
#include "solver/breakage/fragmentation.h"
#include "solver/common/constants.h"

namespace crush {
namespace {

constexpr double kRel = 1e-12;  // the contract's conservation tolerance (relative)
constexpr double kDensity = 2500.0;

struct Loaded {
  ConvexPolyhedron shape;
  GrainState grain;
  StressState stress;
  BreakDecision decision;
};

class RuleContract : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    made_ = make_breakage_rule(GetParam(), test::table1_params());
    ASSERT_EQ(made_.status, BreakageStatus::kOk) << to_string(made_.status);
    ASSERT_NE(made_.rule, nullptr);
  }
  const BreakageRule& rule() const { return *made_.rule; }

  // The test grains: random hulls of the paper's aspect (d about d0 = 2), a box and a rod.
  static std::vector<ConvexPolyhedron> shapes() {
    std::vector<ConvexPolyhedron> s;
    for (std::uint64_t seed = 1; seed <= 4; ++seed)
      s.push_back(test::make_random_grain(10 + 5 * static_cast<int>(seed), seed, Vec3(1.0, 0.9, 0.85)));
    s.push_back(test::make_box(1.4, 1.2, 1.0));
    s.push_back(test::make_box(0.6, 0.7, 2.5));
    return s;
  }
  // Compression along an axis tilted by `tilt` about y (and `spin` about z), with small lateral stresses.
  static StressState compression(double magnitude, double tilt, double spin) {
    const Mat3 R = (Eigen::AngleAxisd(spin, Vec3::UnitZ()) * Eigen::AngleAxisd(tilt, Vec3::UnitY())).toRotationMatrix();
    return test::stress_with_axes(Vec3(-0.05, -0.1, -1.0) * magnitude, R);
  }

  // For every test grain and a few load directions: the first load of a geometric ramp (x2 from 1 Pa to
  // 1e12 Pa in the tests' stress unit) at which the rule breaks the grain; none for a grain it never breaks.
  std::vector<Loaded> breaking_loads(std::uint64_t seed = 7) const {
    std::vector<Loaded> out;
    Rng rng(seed);
    for (const ConvexPolyhedron& shape : shapes()) {
      for (const double tilt : {0.3, kPi / 4, 1.1}) {
        GrainState g = make_grain_state(shape, 0, kDensity);
        rule().init_grain(g, rng);
        for (double m = 1.0; m < 1e12; m *= 2.0) {
          const StressState s = compression(m, tilt, 0.7 * tilt);
          BreakDecision d = rule().decide(g, s, rng);
          EXPECT_STRNE(to_string(d.status), "unknown");
          if (d.breaks) {
            EXPECT_EQ(d.status, BreakageStatus::kOk) << "a decision that breaks has status ok";
            out.push_back({shape, g, s, std::move(d)});
            break;
          }
        }
      }
    }
    return out;
  }

  MadeRule made_;
};

std::string rule_name(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

TEST_P(RuleContract, BuildsUnderItsNameWithItsDeclaredDefaults) {
  EXPECT_EQ(rule().name(), GetParam());
  ASSERT_NE(breakage_rule_description(GetParam()), nullptr);
  EXPECT_GT(std::string(breakage_rule_description(GetParam())).size(), 10u);
  const std::vector<RuleParameter>* params = breakage_rule_parameters(GetParam());
  ASSERT_NE(params, nullptr);
  std::map<std::string, double> defaults;
  for (const RuleParameter& p : *params) {
    EXPECT_EQ(check_rule_parameter(p, p.default_value), "") << p.name;
    EXPECT_GT(std::string(p.meaning).size(), 5u) << p.name;
    EXPECT_GT(std::string(p.unit).size(), 0u) << p.name;
    defaults[p.name] = p.default_value;
  }
  EXPECT_EQ(check_rule_parameters_together(GetParam(), defaults), "");
  // Every declared parameter reaches the factory with the default: explicitly given defaults build too.
  BreakageParams p = test::table1_params();
  p.own = defaults;
  EXPECT_EQ(make_breakage_rule(GetParam(), p).status, BreakageStatus::kOk);
  p.own["no_such_parameter"] = 1.0;
  EXPECT_EQ(make_breakage_rule(GetParam(), p).status, BreakageStatus::kUnknownRuleParameter);
}

TEST_P(RuleContract, UnloadedGrainDoesNotBreak) {
  Rng rng(3);
  for (const ConvexPolyhedron& shape : shapes()) {
    GrainState g = make_grain_state(shape, 0, kDensity);
    rule().init_grain(g, rng);
    const StressState zero = stress_state_from_tensor(Mat3::Zero());
    const BreakDecision d0 = rule().decide(g, zero, rng);
    EXPECT_FALSE(d0.breaks) << "zero stress";
    EXPECT_STRNE(to_string(d0.status), "unknown");
    for (const double m : {1e-6, 1e-3, 1.0}) {  // Table I strengths are 16000-32000 in this unit
      const BreakDecision d = rule().decide(g, compression(m, 0.4, 0.2), rng);
      EXPECT_FALSE(d.breaks) << "stress " << m;
      EXPECT_TRUE(d.cells.empty());
    }
  }
}

TEST_P(RuleContract, BreaksUnderLoadExactlyWhenRegisteredToBreak) {
  const std::vector<Loaded> loads = breaking_loads();
  if (breakage_rule_can_break(GetParam())) {
    EXPECT_EQ(loads.size(), 3 * shapes().size()) << "a rule that can break breaks every test grain under some load";
  } else {
    EXPECT_TRUE(loads.empty());
  }
}

// Volume and mass to 1e-12, convex non-degenerate fragments of generation + 1, in any frame.
TEST_P(RuleContract, SplitConservesVolumeAndMassIntoConvexFragments) {
  int splits = 0;
  for (const Loaded& l : breaking_loads()) {
    const MassProperties parent = compute_mass_properties(l.shape, kDensity);
    const GrainFragments f = fragment_grain(l.shape, Vec3::Zero(), Vec3::Zero(), 2, l.decision, Mat3::Identity(),
                                            0.0, VelocityInheritance::kParent, kDensity);
    EXPECT_STRNE(to_string(f.status), "unknown");
    if (f.status != BreakageStatus::kOk) {
      EXPECT_TRUE(f.children.empty()) << "a refused event makes no fragment";
      continue;
    }
    ++splits;
    ASSERT_GE(f.children.size(), 2u);
    if (l.decision.cells.empty()) EXPECT_EQ(f.children.size(), 2u);
    else EXPECT_EQ(f.children.size(), l.decision.cells.size());
    double v = 0.0, m = 0.0;
    for (const ChildGrain& c : f.children) {
      v += c.mass.volume;
      m += c.mass.mass;
      EXPECT_EQ(c.generation, 3);
      EXPECT_GT(c.mass.volume, tol::kSliverVolumeRel * parent.volume);
      const double scale = std::cbrt(c.mass.volume);
      for (int face = 0; face < c.shape.face_count(); ++face)
        for (const Vec3& x : c.shape.vertices())
          EXPECT_LE(c.shape.face_normal(face).dot(x) - c.shape.face_offset(face), 1e-9 * scale) << "not convex";
    }
    EXPECT_NEAR(v, parent.volume, kRel * parent.volume);
    EXPECT_NEAR(m, parent.mass, kRel * parent.mass);
    EXPECT_GT(f.cut_area, 0.0);
    // The same event in a rotated frame (the simulation's world frame): the same volumes.
    const Mat3 R = Eigen::AngleAxisd(0.9, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const ConvexPolyhedron rotated = l.shape.transformed(Pose{Quat(R), Vec3(0.3, -0.2, 5.0)});
    const GrainFragments g = fragment_grain(rotated, Vec3::Zero(), Vec3::Zero(), 2, l.decision, R, 0.0,
                                            VelocityInheritance::kParent, kDensity);
    ASSERT_EQ(g.status, BreakageStatus::kOk);
    ASSERT_EQ(g.children.size(), f.children.size());
    for (std::size_t k = 0; k < f.children.size(); ++k)
      EXPECT_NEAR(g.children[k].mass.volume, f.children[k].mass.volume, 1e-10 * parent.volume);
  }
  if (breakage_rule_can_break(GetParam())) EXPECT_GT(splits, 0);
}

TEST_P(RuleContract, MomentumInheritedAsDocumented) {
  const Vec3 v(0.3, -1.2, 0.5), w(2.0, 0.7, -1.5);
  for (const Loaded& l : breaking_loads()) {
    const MassProperties parent = compute_mass_properties(l.shape, kDensity);
    const Vec3 p0 = parent.mass * v;
    const Vec3 L0 = parent.inertia * w + parent.mass * parent.centroid.cross(v);
    for (const VelocityInheritance inh : {VelocityInheritance::kParent, VelocityInheritance::kRigidConsistent}) {
      const GrainFragments f = fragment_grain(l.shape, v, w, 0, l.decision, Mat3::Identity(), 0.0, inh, kDensity);
      if (f.status != BreakageStatus::kOk) continue;
      Vec3 p = Vec3::Zero(), L = Vec3::Zero();
      for (const ChildGrain& c : f.children) {
        EXPECT_EQ(c.angular_velocity, w);
        if (inh == VelocityInheritance::kParent) EXPECT_EQ(c.velocity, v);
        p += c.mass.mass * c.velocity;
        L += c.mass.inertia * c.angular_velocity + c.mass.mass * c.mass.centroid.cross(c.velocity);
      }
      EXPECT_LE((p - p0).norm(), kRel * p0.norm()) << to_string(inh);
      if (inh == VelocityInheritance::kRigidConsistent) EXPECT_LE((L - L0).norm(), kRel * L0.norm());
    }
  }
}

TEST_P(RuleContract, MinVolumeRespected) {
  int checked = 0;
  for (const Loaded& l : breaking_loads()) {
    const GrainFragments free = fragment_grain(l.shape, Vec3::Zero(), Vec3::Zero(), 0, l.decision, Mat3::Identity(),
                                               0.0, VelocityInheritance::kParent, kDensity);
    if (free.status != BreakageStatus::kOk) continue;
    double smallest = free.children[0].mass.volume;
    for (const ChildGrain& c : free.children) smallest = std::min(smallest, c.mass.volume);
    const GrainFragments above = fragment_grain(l.shape, Vec3::Zero(), Vec3::Zero(), 0, l.decision, Mat3::Identity(),
                                                smallest * (1 + 1e-9), VelocityInheritance::kParent, kDensity);
    EXPECT_EQ(above.status, BreakageStatus::kSplitRefused);
    EXPECT_EQ(above.split_status, SplitStatus::kPartBelowMinVolume);
    EXPECT_TRUE(above.children.empty());
    const GrainFragments below = fragment_grain(l.shape, Vec3::Zero(), Vec3::Zero(), 0, l.decision, Mat3::Identity(),
                                                smallest * (1 - 1e-9), VelocityInheritance::kParent, kDensity);
    EXPECT_EQ(below.status, BreakageStatus::kOk);
    for (const ChildGrain& c : below.children) EXPECT_GT(c.mass.volume, smallest * (1 - 1e-9));
    ++checked;
  }
  if (breakage_rule_can_break(GetParam())) EXPECT_GT(checked, 0);
}

bool same_bits(const BreakDecision& a, const BreakDecision& b) {
  auto eq = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  if (a.status != b.status || a.breaks != b.breaks || a.mode != b.mode || !eq(a.sigma_eff, b.sigma_eff) ||
      !eq(a.sigma_critical, b.sigma_critical) || a.plane_normal != b.plane_normal || a.cells.size() != b.cells.size())
    return false;
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    if (a.cells[i].size() != b.cells[i].size()) return false;
    for (std::size_t j = 0; j < a.cells[i].size(); ++j)
      if (a.cells[i][j].normal != b.cells[i][j].normal || !eq(a.cells[i][j].offset, b.cells[i][j].offset)) return false;
  }
  return true;
}

TEST_P(RuleContract, SameSeedSameBits) {
  const std::vector<Loaded> a = breaking_loads(11), b = breaking_loads(11);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(same_bits(a[i].decision, b[i].decision)) << i;
    const GrainFragments fa = fragment_grain(a[i].shape, Vec3::Zero(), Vec3::Zero(), 0, a[i].decision,
                                             Mat3::Identity(), 0.0, VelocityInheritance::kParent, kDensity);
    const GrainFragments fb = fragment_grain(b[i].shape, Vec3::Zero(), Vec3::Zero(), 0, b[i].decision,
                                             Mat3::Identity(), 0.0, VelocityInheritance::kParent, kDensity);
    ASSERT_EQ(fa.children.size(), fb.children.size());
    for (std::size_t k = 0; k < fa.children.size(); ++k) {
      ASSERT_EQ(fa.children[k].shape.vertex_count(), fb.children[k].shape.vertex_count());
      for (int j = 0; j < fa.children[k].shape.vertex_count(); ++j)
        EXPECT_EQ(fa.children[k].shape.vertex(j), fb.children[k].shape.vertex(j));
    }
  }
  // And the stream: the same draws for the same sequence of calls.
  Rng r1(5), r2(5);
  for (const ConvexPolyhedron& shape : shapes()) {
    GrainState g1 = make_grain_state(shape, 0, kDensity), g2 = g1;
    rule().init_grain(g1, r1);
    rule().init_grain(g2, r2);
    EXPECT_EQ(g1.pf_sample, g2.pf_sample);
    EXPECT_TRUE(same_bits(rule().decide(g1, compression(5e4, 0.5, 0.1), r1), rule().decide(g2, compression(5e4, 0.5, 0.1), r2)));
  }
  EXPECT_EQ(r1.draws(), r2.draws());
}

// Bad input is refused by a named status, never a break.
TEST_P(RuleContract, BadInputGivesANamedStatusAndNoBreak) {
  Rng rng(1);
  GrainState g = make_grain_state(shapes()[0], 0, kDensity);
  rule().init_grain(g, rng);
  StressState bad = compression(1e6, 0.3, 0.1);
  bad.status = BreakageStatus::kNonFiniteInput;
  bad.principal(0) = std::nan("");
  const BreakDecision d = rule().decide(g, bad, rng);
  EXPECT_FALSE(d.breaks);
  EXPECT_STRNE(to_string(d.status), "unknown");
  GrainState flat = g;
  flat.measures.circumscribed_diameter = 0.0;
  flat.measures.centroid_diameter = 0.0;
  const BreakDecision e = rule().decide(flat, compression(1e6, 0.3, 0.1), rng);
  EXPECT_FALSE(e.breaks && e.status != BreakageStatus::kOk);
  EXPECT_STRNE(to_string(e.status), "unknown");
}

INSTANTIATE_TEST_SUITE_P(Registry, RuleContract, ::testing::ValuesIn(breakage_rule_names()), rule_name);

}  // namespace
}  // namespace crush
