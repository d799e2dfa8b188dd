#include "validation/packed_bed_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "solver/common/constants.h"
#include "solver/dynamics/world.h"
#include "validation/gsl_samples.h"

namespace crush::validation::packed_bed {
namespace {

using stats::Status;
using stats::testing::GslRng;

// Inverse-CDF draw from x^-alpha on [lo, hi].
std::vector<double> truncated_power_law(const GslRng& rng, std::size_t n, double alpha, double lo, double hi) {
  return rng.draw(n, [=](gsl_rng* r) {
    const double u = gsl_rng_uniform(r);
    const double a = std::pow(lo, 1.0 - alpha), b = std::pow(hi, 1.0 - alpha);
    return std::pow(a + u * (b - a), 1.0 / (1.0 - alpha));
  });
}

FragmentRecord fragment(std::int64_t id, double d, int generation = 0, int z = 0, double volume = -1.0) {
  FragmentRecord f;
  f.id = id;
  f.diameter_m = d;
  f.volume_m3 = volume >= 0.0 ? volume : d * d * d;
  f.generation = generation;
  f.coordination = z;
  return f;
}

ContactPairRecord contact(std::int64_t a, std::int64_t b, double fn, Vec3 n = Vec3::UnitZ(), int ga = 0, int gb = 0) {
  ContactPairRecord c;
  c.id_a = a;
  c.id_b = b;
  c.normal_force_N = fn;
  c.normal = n;
  c.generation_a = a < 0 ? -1 : ga;
  c.generation_b = gb;
  return c;
}

// ------------------------------------------------------------------------------------------- sizes
TEST(PackedBedSizes, NormalisesByTheLargestOrAGivenDiameter) {
  Snapshot s;
  s.fragments = {fragment(1, 0.05), fragment(2, 0.025), fragment(3, 0.01)};
  const NormalisedSizes a = normalised_sizes(s);
  ASSERT_EQ(a.status, Status::kOk);
  EXPECT_DOUBLE_EQ(a.d_max_m, 0.05);
  EXPECT_DOUBLE_EQ(a.x[0], 1.0);
  EXPECT_DOUBLE_EQ(a.x[1], 0.5);
  EXPECT_DOUBLE_EQ(a.x[2], 0.2);
  const NormalisedSizes b = normalised_sizes(s, 0.1);
  ASSERT_EQ(b.status, Status::kOk);
  EXPECT_DOUBLE_EQ(b.x[0], 0.5);
  const NormalisedSizes p = pool({a, b, NormalisedSizes{}});
  ASSERT_EQ(p.status, Status::kOk);
  EXPECT_EQ(p.x.size(), 6u);
  EXPECT_DOUBLE_EQ(p.d_max_m, 0.1);
}

TEST(PackedBedSizes, BadInput) {
  Snapshot s;
  EXPECT_EQ(normalised_sizes(s).status, Status::kTooFewPoints);
  s.fragments = {fragment(1, 0.05), fragment(2, 0.0)};
  EXPECT_EQ(normalised_sizes(s).status, Status::kNonPositive);
  s.fragments = {fragment(1, 0.05), fragment(2, std::nan(""))};
  EXPECT_EQ(normalised_sizes(s).status, Status::kInvalidInput);
  EXPECT_EQ(pool({}).status, Status::kTooFewPoints);
}

// A known power law on [0.2, 1] (alpha = 2.45, 20000 points) plus 20000 fine fragments below the cut (the
// paper's "fat tail"), which change the density's normalisation but not its slope.
TEST(PackedBedPsd, RecoversAKnownExponent) {
  const GslRng rng(11);
  std::vector<double> x = truncated_power_law(rng, 20000, 2.45, 0.2, 1.0);
  const std::vector<double> fine = rng.draw(20000, [](gsl_rng* r) { return 0.01 + 0.19 * gsl_rng_uniform(r); });
  x.insert(x.end(), fine.begin(), fine.end());
  const PsdExponent p = psd_exponent(x);
  ASSERT_EQ(p.status, Status::kOk);
  ASSERT_EQ(p.mle.status, Status::kOk);
  EXPECT_EQ(p.n_total, 40000);
  EXPECT_GE(p.n_tail, 20000);  // the fine draws stop below 0.2 but may reach it
  EXPECT_EQ(p.lsq.bins_used, kPsdBins);
  // Log bins of equal width leave the slope of a pure power law unbiased; with >= 800 points per bin the
  // slope's standard error is ~0.03, so 0.1 is about 3 of them. The truncated MLE's standard error is
  // 1/sqrt(n Var ln x) ~ 0.017: 0.06 is about 3.5 of them.
  EXPECT_NEAR(p.lsq.alpha, 2.45, 0.1);
  EXPECT_NEAR(p.mle.alpha, 2.45, 0.06);
  EXPECT_TRUE(p.mle.ci_alpha.contains(2.45));
  EXPECT_LT(p.lsq.se_alpha, 0.1);
  // The same numbers twice (determinism of a pure function).
  const PsdExponent q = psd_exponent(x);
  EXPECT_EQ(std::memcmp(&p.lsq.alpha, &q.lsq.alpha, sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(&p.mle.alpha, &q.mle.alpha, sizeof(double)), 0);
}

TEST(PackedBedPsd, ADifferentExponentIsNotMistakenFor245) {
  const GslRng rng(12);
  const std::vector<double> x = truncated_power_law(rng, 5000, 1.5, 0.2, 1.0);
  const PsdExponent p = psd_exponent(x);
  ASSERT_EQ(p.status, Status::kOk);
  EXPECT_NEAR(p.lsq.alpha, 1.5, 0.15);
  EXPECT_GT(std::fabs(p.mle.alpha - 2.45), 0.7);
}

TEST(PackedBedPsd, TooFewFragmentsInTheTail) {
  const PsdExponent p = psd_exponent({0.05, 0.1, 0.3, 0.9});
  EXPECT_NE(p.status, Status::kOk);  // two non-empty bins at most
  EXPECT_EQ(p.n_tail, 2);
}

NormalisedSizes sizes_of(const std::vector<double>& x) {
  NormalisedSizes s;
  s.status = Status::kOk;
  s.d_max_m = 1.0;
  s.x = x;
  for (double v : x) s.volume_m3.push_back(v * v * v);
  s.coordination.assign(x.size(), 0.0);
  return s;
}

TEST(PackedBedPsd, SteadyStateDistances) {
  const GslRng rng(13);
  const std::vector<double> a = rng.lognormal(3000, -0.3, 0.4);
  const std::vector<double> b = rng.lognormal(3000, -1.0, 0.4);
  const std::vector<double> c = rng.lognormal(3000, -1.2, 0.4);
  // Converging: a -> b (big shift), b -> c (small), c -> c (none).
  const SteadyState s = psd_steady_state({sizes_of(a), sizes_of(b), sizes_of(c), sizes_of(c)});
  ASSERT_EQ(s.status, Status::kOk);
  ASSERT_EQ(s.ks_distance.size(), 3u);
  EXPECT_GT(s.first, 0.4);  // a and b: medians 0.7 sigma apart in ln x, volume-weighted
  EXPECT_GT(s.ks_distance[1], 0.05);
  EXPECT_LT(s.ks_distance[1], s.first);
  EXPECT_DOUBLE_EQ(s.last, 0.0);  // identical samples
  EXPECT_TRUE(s.approaching);
  // Diverging: the reverse order.
  const SteadyState r = psd_steady_state({sizes_of(c), sizes_of(c), sizes_of(b), sizes_of(a)});
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_FALSE(r.approaching);
  EXPECT_EQ(psd_steady_state({sizes_of(a), sizes_of(b)}).status, Status::kTooFewPoints);
  EXPECT_NE(psd_steady_state({sizes_of(a), NormalisedSizes{}, sizes_of(b)}).status, Status::kOk);
}

// ------------------------------------------------------------------------------------------- coordination
// <z> = a exp(c x) exactly on integer z: z = 1, 2, 4, ... 64 at x = 0.35 ... 0.95, i.e. c = 10 ln 2.
TEST(PackedBedCoordination, ExactExponential) {
  std::vector<double> x, z;
  for (int k = 0; k < 7; ++k)
    for (int rep = 0; rep < 4; ++rep) {
      x.push_back(0.35 + 0.1 * k);
      z.push_back(std::ldexp(1.0, k));
    }
  // Small fragments outside the fit range, with a z that would spoil the fit if used.
  for (int rep = 0; rep < 5; ++rep) {
    x.push_back(0.15);
    z.push_back(50.0);
  }
  const CoordinationProfile p = coordination_profile(x, z);
  ASSERT_EQ(p.status, Status::kOk);
  EXPECT_NEAR(p.fit.rate, 10.0 * std::log(2.0), 1e-9);
  EXPECT_NEAR(p.fit.amplitude, std::exp(-10.0 * std::log(2.0) * 0.35), 1e-9);
  EXPECT_NEAR(p.fit.r_squared, 1.0, 1e-12);
  ASSERT_EQ(p.centre.size(), 8u);
  EXPECT_FALSE(p.fitted[0]);  // the bin at 0.15
  EXPECT_TRUE(p.fitted[1]);
  EXPECT_DOUBLE_EQ(p.mean_z[0], 50.0);
  EXPECT_DOUBLE_EQ(p.se_z[1], 0.0);
  EXPECT_EQ(p.count[1], 4);
}

TEST(PackedBedCoordination, BinCentreIsTheMembersMeanAndSparseBinsAreNotFitted) {
  // Two fragments at 0.31 and 0.39 (mean 0.35), three at 0.55, three at 0.75, one at 0.95.
  const std::vector<double> x = {0.31, 0.39, 0.55, 0.55, 0.55, 0.75, 0.75, 0.75, 0.95};
  const std::vector<double> z = {2.0, 4.0, 5.0, 6.0, 7.0, 9.0, 10.0, 11.0, 99.0};
  CoordinationOptions o;
  o.min_per_bin = 2;
  const CoordinationProfile p = coordination_profile(x, z, o);
  ASSERT_EQ(p.status, Status::kOk);
  EXPECT_DOUBLE_EQ(p.centre[0], 0.35);
  EXPECT_DOUBLE_EQ(p.mean_z[0], 3.0);
  EXPECT_NEAR(p.se_z[0], std::sqrt(2.0 / 2.0), 1e-12);  // sample sd sqrt(2), over sqrt(2)
  EXPECT_FALSE(p.fitted.back());                        // one fragment at 0.95
  EXPECT_EQ(p.fit.line.n, 3);
}

TEST(PackedBedCoordination, TooFewBinsAndBadInput) {
  EXPECT_EQ(coordination_profile({0.5, 0.5, 0.5, 0.9, 0.9, 0.9}, {1, 1, 1, 2, 2, 2}).status, Status::kTooFewPoints);
  EXPECT_EQ(coordination_profile({0.5}, {1.0, 2.0}).status, Status::kInvalidInput);
  EXPECT_EQ(coordination_profile({std::nan("")}, {1.0}).status, Status::kInvalidInput);
}

TEST(PackedBedCoordination, RateAgainstLoadIsTheStraightLineOfThePublishedValues) {
  // The paper's c(F) (Sec. III B) lie on a line of slope 0.275 / 12 kN.
  const stats::LineFit l = coordination_rate_against_load({54, 66, 78, 90, 102, 30}, {1.0, 1.275, 1.55, 1.825, 2.1, std::nan("")});
  ASSERT_EQ(l.status, Status::kOk);
  EXPECT_EQ(l.n, 5);
  EXPECT_NEAR(l.slope, 0.275 / 12.0, 1e-12);
  EXPECT_NEAR(l.r_squared, 1.0, 1e-12);
}

// A 3 x 3 x 3 cubic lattice of grains (id = 1 + i + 3 j + 9 k) touching their face neighbours, the bottom
// layer on the bottom plate and the top layer under the top plate: grain-grain coordination 3 at the
// corners, 4 on the edges, 5 on the faces, 6 in the centre; the plates add one in the outer layers.
struct Lattice {
  Snapshot snap;
  static std::int64_t id(int i, int j, int k) { return 1 + i + 3 * j + 9 * k; }
  Lattice(double vertical_force, double horizontal_force, double middle_vertical_force, double wall_force) {
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          FragmentRecord f = fragment(id(i, j, k), 0.05);
          f.position = Vec3(i, j, k) * 0.05;
          snap.fragments.push_back(f);
          if (i < 2) snap.contacts.push_back(contact(id(i, j, k), id(i + 1, j, k), horizontal_force, Vec3::UnitX()));
          if (j < 2) snap.contacts.push_back(contact(id(i, j, k), id(i, j + 1, k), horizontal_force, Vec3::UnitY()));
          if (k < 2)
            snap.contacts.push_back(
                contact(id(i, j, k), id(i, j, k + 1), k == 1 ? middle_vertical_force : vertical_force, Vec3::UnitZ()));
          if (k == 0) snap.contacts.push_back(contact(kBottomPlate, id(i, j, k), wall_force, Vec3::UnitZ()));
          if (k == 2) snap.contacts.push_back(contact(kTopPlate, id(i, j, k), wall_force, -Vec3::UnitZ()));
          if (i == 0) snap.contacts.push_back(contact(kCylinder, id(i, j, k), wall_force, Vec3::UnitX()));
        }
  }
};

TEST(PackedBedCoordination, LatticeCoordinationFromContacts) {
  const Lattice lat(2.0, 0.5, 2.0, 2.0);
  const std::vector<int> z = coordination_from_contacts(lat.snap, false);
  const std::vector<int> zw = coordination_from_contacts(lat.snap, true);
  ASSERT_EQ(z.size(), 27u);
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const std::size_t n = static_cast<std::size_t>(Lattice::id(i, j, k) - 1);
        const int outer = (i != 1) + (j != 1) + (k != 1);  // faces of the cube this grain lies on
        EXPECT_EQ(z[n], 6 - outer) << i << j << k;
        const int walls = (k != 1) + (i == 0);
        EXPECT_EQ(zw[n], 6 - outer + walls) << i << j << k;
      }
}

// ------------------------------------------------------------------------------------------- anisotropy
TEST(PackedBedAnisotropy, ZenithAngle) {
  EXPECT_DOUBLE_EQ(zenith_angle_deg(Vec3(0, 0, 1)), 0.0);
  EXPECT_DOUBLE_EQ(zenith_angle_deg(Vec3(0, 0, -3)), 180.0);
  EXPECT_NEAR(zenith_angle_deg(Vec3(2, 0, 0)), 90.0, 1e-12);
  EXPECT_NEAR(zenith_angle_deg(Vec3(1, 1, std::sqrt(2.0))), 45.0, 1e-12);
  EXPECT_TRUE(std::isnan(zenith_angle_deg(Vec3::Zero())));
  EXPECT_TRUE(std::isnan(zenith_angle_deg(Vec3(std::nan(""), 0, 1))));
  EXPECT_DOUBLE_EQ(legendre_p2(1.0), 1.0);
  EXPECT_DOUBLE_EQ(legendre_p2(0.0), -0.5);
}

Vec3 random_direction(gsl_rng* r) {
  double x, y, z;
  gsl_ran_dir_3d(r, &x, &y, &z);
  return Vec3(x, y, z);
}

std::vector<ContactPairRecord> anisotropic_contacts(const GslRng& rng, std::size_t n, double f0, double a,
                                                    double noise, int generation) {
  std::vector<ContactPairRecord> out;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 nrm = random_direction(rng.get());
    double f = f0 * (1.0 + a * legendre_p2(nrm.z()));
    if (noise > 0.0) f *= 1.0 + gsl_ran_gaussian(rng.get(), noise);
    out.push_back(contact(static_cast<std::int64_t>(2 * i + 1), static_cast<std::int64_t>(2 * i + 2), f, nrm,
                          generation, generation));
  }
  return out;
}

TEST(PackedBedAnisotropy, ExactSecondOrderLawIsRecovered) {
  const GslRng rng(21);
  std::vector<ContactPairRecord> c = anisotropic_contacts(rng, 5000, 3.0, 0.6, 0.0, 1);
  const ForceAnisotropy a = force_anisotropy(c, ContactSet::kAllGrains);
  ASSERT_EQ(a.status, Status::kOk);
  EXPECT_NEAR(a.a_n, 0.6, 1e-10);
  EXPECT_NEAR(a.f0_N, 3.0, 1e-10);
  EXPECT_EQ(a.contacts, 5000);
  // Eq. (6): the maximum of the normalised profile is 1, at a polar bin; the equator is lowest.
  ASSERT_EQ(a.normalised.size(), static_cast<std::size_t>(kAnisotropyBins));
  double top = 0.0;
  for (double v : a.normalised) top = std::max(top, v);
  EXPECT_DOUBLE_EQ(top, 1.0);
  EXPECT_GT(a.normalised.front(), 0.95);
  EXPECT_GT(a.normalised.back(), 0.95);
  const std::size_t eq = static_cast<std::size_t>(kAnisotropyBins / 2);
  // At 90 degrees f = f0 (1 - a/2) = 0.7 f0 against ~1.6 f0 at the poles (bin-averaged: the 5 degree bin
  // centre sits where P2 is within 0.02 of its extreme).
  EXPECT_NEAR(a.normalised[eq], 0.7 / 1.6, 0.03);
}

TEST(PackedBedAnisotropy, BinnedProfileOnBinCentres) {
  // One contact per bin, exactly at the bin centre, f = 1 + cos^2 phi: <f_n>* = (1 + cos^2) / max.
  std::vector<ContactPairRecord> c;
  const double w = 180.0 / kAnisotropyBins;
  double fmax = 0.0;
  for (int k = 0; k < kAnisotropyBins; ++k) {
    const double phi = (k + 0.5) * w * kPi / 180.0;
    const double f = 1.0 + std::cos(phi) * std::cos(phi);
    fmax = std::max(fmax, f);
    c.push_back(contact(2 * k + 1, 2 * k + 2, f, Vec3(std::sin(phi), 0.0, std::cos(phi))));
  }
  const ForceAnisotropy a = force_anisotropy(c, ContactSet::kAllGrains);
  ASSERT_EQ(a.status, Status::kOk);
  for (int k = 0; k < kAnisotropyBins; ++k) {
    const std::size_t b = static_cast<std::size_t>(k);
    const double phi = a.phi_deg[b] * kPi / 180.0;
    EXPECT_EQ(a.count[b], 1);
    EXPECT_NEAR(a.normalised[b], (1.0 + std::cos(phi) * std::cos(phi)) / fmax, 1e-12);
  }
}

TEST(PackedBedAnisotropy, NoisyForcesAndTheGenerationFilter) {
  const GslRng rng(22);
  // N2 material: gen 1, vertical (a = 0.6) with 20% noise per contact.
  std::vector<ContactPairRecord> c = anisotropic_contacts(rng, 20000, 2.0, 0.6, 0.2, 1);
  // Small fragments (gen 5) with forces pushed sideways, and wall contacts with huge vertical forces: both
  // must stay out of N2, the walls out of N1 too.
  const std::vector<ContactPairRecord> small = anisotropic_contacts(rng, 20000, 2.0, -0.8, 0.2, 5);
  c.insert(c.end(), small.begin(), small.end());
  for (int i = 0; i < 50; ++i) c.push_back(contact(kBottomPlate, i + 1, 1e6, Vec3::UnitZ()));
  const ForceAnisotropy big = force_anisotropy(c, ContactSet::kFewGenerations);
  const ForceAnisotropy all = force_anisotropy(c, ContactSet::kAllGrains);
  ASSERT_EQ(big.status, Status::kOk);
  ASSERT_EQ(all.status, Status::kOk);
  EXPECT_EQ(big.contacts, 20000);
  EXPECT_EQ(all.contacts, 40000);
  // se(a_n) ~ 0.2 / sqrt(20000 Var P2) with Var P2 = 1/5 under isotropic normals: 0.003; 0.02 is ~6 of them.
  EXPECT_NEAR(big.a_n, 0.6, 0.02);
  EXPECT_TRUE(big.ci_a_n.contains(0.6));
  EXPECT_LT(big.se_a_n, 0.01);
  // N1 mixes +0.6 and -0.8 with equal f0 and equal numbers: a_n = (0.6 - 0.8) / 2 = -0.1.
  EXPECT_NEAR(all.a_n, -0.1, 0.02);
}

TEST(PackedBedAnisotropy, IsotropicAndDegenerateAndBadInput) {
  const GslRng rng(23);
  const ForceAnisotropy iso = force_anisotropy(anisotropic_contacts(rng, 20000, 1.0, 0.0, 0.3, 0), ContactSet::kAllGrains);
  ASSERT_EQ(iso.status, Status::kOk);
  EXPECT_TRUE(iso.ci_a_n.contains(0.0));
  EXPECT_LT(std::fabs(iso.a_n), 0.02);
  std::vector<ContactPairRecord> vertical = {contact(1, 2, 1.0), contact(3, 4, 2.0), contact(5, 6, 3.0)};
  const ForceAnisotropy v = force_anisotropy(vertical, ContactSet::kAllGrains);
  EXPECT_EQ(v.status, Status::kDegenerate);  // every normal along z: a_n undefined
  EXPECT_DOUBLE_EQ(v.normalised.front(), 1.0);
  EXPECT_EQ(force_anisotropy({contact(1, 2, 1.0)}, ContactSet::kAllGrains).status, Status::kTooFewPoints);
  EXPECT_EQ(force_anisotropy({contact(1, 2, std::nan(""))}, ContactSet::kAllGrains).status, Status::kInvalidInput);
  EXPECT_EQ(force_anisotropy({contact(1, 2, 1.0, Vec3::Zero())}, ContactSet::kAllGrains).status, Status::kInvalidInput);
  EXPECT_STREQ(to_string(ContactSet::kFewGenerations), "few_generations");
}

// ------------------------------------------------------------------------------------------- force chains
TEST(PackedBedForceChains, LatticeWithStrongColumnsSpans) {
  // Vertical contacts 2, horizontal 0.5: the mean over grain-grain contacts is (18 * 2 + 36 * 0.5) / 54 = 1,
  // so exactly the columns are strong.
  const Lattice lat(2.0, 0.5, 2.0, 2.0);
  const ForceChains fc = force_chains(lat.snap);
  ASSERT_EQ(fc.status, Status::kOk);
  EXPECT_DOUBLE_EQ(fc.threshold_N, 1.0);
  EXPECT_EQ(fc.nodes, 27);
  EXPECT_EQ(fc.strong_edges, 18);
  EXPECT_EQ(fc.bottom_links, 9);
  EXPECT_EQ(fc.top_links, 9);
  EXPECT_TRUE(fc.spans);
  EXPECT_EQ(fc.spanning_cluster, 27);
  EXPECT_EQ(fc.largest_cluster, 3);  // one column: plates do not merge columns
  EXPECT_NEAR(fc.largest_cluster_fraction, 3.0 / 27.0, 1e-15);
}

TEST(PackedBedForceChains, LatticeWithAWeakMiddleLayerDoesNotSpan) {
  // Middle-to-top vertical contacts weak: threshold (9 * 2 + 9 * 0.5 + 36 * 0.5) / 54 = 0.75.
  const Lattice lat(2.0, 0.5, 0.5, 2.0);
  const ForceChains fc = force_chains(lat.snap);
  ASSERT_EQ(fc.status, Status::kOk);
  EXPECT_DOUBLE_EQ(fc.threshold_N, 0.75);
  EXPECT_FALSE(fc.spans);
  EXPECT_EQ(fc.spanning_cluster, 0);
  EXPECT_EQ(fc.largest_cluster, 2);
}

// A chain bottom - 1 - 2 - 3 - top of strong contacts, with weak side contacts to grains 4 and 5.
Snapshot chain(double middle_force, int generation_of_2) {
  Snapshot s;
  s.fragments = {fragment(1, 0.05), fragment(2, 0.05, generation_of_2), fragment(3, 0.05), fragment(4, 0.05),
                 fragment(5, 0.05)};
  s.contacts = {contact(kBottomPlate, 1, 10.0), contact(1, 2, 10.0), contact(2, 3, middle_force),
                contact(kTopPlate, 3, 10.0, -Vec3::UnitZ()), contact(1, 4, 1.0, Vec3::UnitX()),
                contact(3, 5, 1.0, Vec3::UnitX()), contact(4, 5, 1.0, Vec3::UnitX())};
  return s;
}

TEST(PackedBedForceChains, ChainThatSpansAndOneThatDoesNot) {
  const ForceChains yes = force_chains(chain(10.0, 0));
  ASSERT_EQ(yes.status, Status::kOk);
  EXPECT_DOUBLE_EQ(yes.threshold_N, (10.0 + 10.0 + 3.0) / 5.0);
  EXPECT_TRUE(yes.spans);
  EXPECT_EQ(yes.spanning_cluster, 3);
  EXPECT_EQ(yes.largest_cluster, 3);
  EXPECT_EQ(yes.strong_edges, 2);
  // The middle link below the mean: the chain is cut.
  const ForceChains cut = force_chains(chain(1.0, 0));
  ASSERT_EQ(cut.status, Status::kOk);
  EXPECT_FALSE(cut.spans);
  EXPECT_EQ(cut.largest_cluster, 2);
  // The middle grain has broken 4 times: it is not in the network of grains of < 4 generations.
  const ForceChains gen = force_chains(chain(10.0, kGenerationLimit));
  ASSERT_EQ(gen.status, Status::kOk);
  EXPECT_EQ(gen.nodes, 4);
  EXPECT_FALSE(gen.spans);
  EXPECT_EQ(gen.largest_cluster, 1);
  // A stricter threshold (3 x mean = 13.8) leaves no strong contact.
  ForceChainOptions strict;
  strict.strong_factor = 3.0;
  EXPECT_FALSE(force_chains(chain(10.0, 0), strict).spans);
}

TEST(PackedBedForceChains, BadInput) {
  Snapshot s;
  EXPECT_EQ(force_chains(s).status, Status::kTooFewPoints);
  s = chain(10.0, 0);
  s.contacts[1].normal_force_N = std::nan("");
  EXPECT_EQ(force_chains(s).status, Status::kInvalidInput);
  ForceChainOptions bad;
  bad.strong_factor = -1.0;
  EXPECT_EQ(force_chains(chain(10.0, 0), bad).status, Status::kInvalidInput);
}

// ------------------------------------------------------------------------------------------- mechanics
RunRecord ramp_record() {
  RunRecord r;
  r.ok = true;
  r.status = "stop_force";
  r.plate_start_height_m = 0.5;
  for (int i = 0; i <= 10; ++i) {
    TimeRow row;
    row.t_s = i;
    row.load_N = 1000.0 * i;
    row.u_z_m = 0.01 * i;
    row.h_m = 0.5 - row.u_z_m;
    r.series.push_back(row);
  }
  r.final_u_z_m = 0.1;
  BreakEvent e;
  e.time_s = 2.5;
  e.top_force_N = 1234.0;
  r.first_break = e;
  return r;
}

TEST(PackedBedMechanics, FirstFractureAndFinalStrain) {
  const Mechanics m = mechanics(ramp_record());
  ASSERT_EQ(m.status, Status::kOk);
  EXPECT_TRUE(m.fractured);
  EXPECT_NEAR(m.first_fracture_load_N, 2500.0, 1e-9);
  EXPECT_NEAR(m.first_fracture_u_z_m, 0.025, 1e-15);
  EXPECT_NEAR(m.first_fracture_strain, 0.05, 1e-15);
  EXPECT_DOUBLE_EQ(m.final_load_N, 10000.0);
  EXPECT_DOUBLE_EQ(m.final_strain, 0.2);
  EXPECT_DOUBLE_EQ(m.start_height_m, 0.5);
}

TEST(PackedBedMechanics, NoBreakNoSeriesNoHeight) {
  RunRecord r = ramp_record();
  r.first_break.reset();
  const Mechanics m = mechanics(r);
  ASSERT_EQ(m.status, Status::kOk);
  EXPECT_FALSE(m.fractured);
  EXPECT_TRUE(std::isnan(m.first_fracture_load_N));
  // Without a start height it is read off the first row (h + u_z).
  r.plate_start_height_m = 0.0;
  EXPECT_DOUBLE_EQ(mechanics(r).start_height_m, 0.5);
  r.series.clear();
  EXPECT_EQ(mechanics(r).status, Status::kTooFewPoints);
  RunRecord z = ramp_record();
  z.plate_start_height_m = 0.0;
  for (TimeRow& row : z.series) row.h_m = -row.u_z_m;
  EXPECT_EQ(mechanics(z).status, Status::kDegenerate);
}

TEST(PackedBedMechanics, InterpolationClampsAtTheEnds) {
  const RunRecord r = ramp_record();
  EXPECT_DOUBLE_EQ(interpolate_series(r.series, -5.0, &TimeRow::load_N), 0.0);
  EXPECT_DOUBLE_EQ(interpolate_series(r.series, 50.0, &TimeRow::load_N), 10000.0);
  EXPECT_DOUBLE_EQ(interpolate_series(r.series, 3.0, &TimeRow::u_z_m), 0.03);
  EXPECT_TRUE(std::isnan(interpolate_series({}, 1.0, &TimeRow::load_N)));
}

}  // namespace
}  // namespace crush::validation::packed_bed
