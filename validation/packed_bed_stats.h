// Statistics of the confined packed bed (Iliev, Wittel & Herrmann 2019, Sec. III B, Figs. 8-12), as pure
// functions of the ensemble's snapshots and records (validation/ensemble.h). No I/O, no simulation.
//
//   Fig. 11  normalised_sizes, psd_exponent (log-binned least squares as the paper does, beside the
//            truncated Clauset MLE), psd_steady_state (KS distance between successive loads)
//   Fig. 12  coordination_profile (<z> binned in d/d_max, exponential fit on [0.3, 1]),
//            coordination_rate_against_load (c(F), a straight line), coordination_from_contacts
//   Fig. 10  zenith_angle_deg, force_anisotropy (<f_n>(phi), Eq. (5); <f_n>*(phi), Eq. (6); a_n)
//   Fig. 9   force_chains (strong contacts between grains of < 4 generations, plates as nodes; Boost.Graph)
//   Fig. 8   mechanics (load and strain at the first fracture, final strain)
//
// Wall contacts: ContactPairRecord carries a wall as id_a = kBottomPlate (-1), kTopPlate (-2) or
// kCylinder (-3) with generation_a = -1, the grain as id_b (solver/scene/observers.cpp), so the plates
// are read from the records, not guessed from positions.
//
// Every function returns a struct whose first member is a crush::stats::Status; numbers of a result that
// is not kOk are unspecified (NaN where cheap).
#pragma once

#include <cstdint>
#include <vector>

#include "solver/common/types.h"
#include "validation/ensemble.h"
#include "validation/stats/linear_fit.h"
#include "validation/stats/power_law.h"
#include "validation/stats/status.h"

namespace crush::validation::packed_bed {

// ---------------------------------------------------------------- named defaults (units stated)
// Fig. 11(b): the power law is fitted for d > 0.2 d_max ("where the effects from the size threshold are no
// longer present"), up to the largest fragment. Unit: d / d_max.
inline constexpr double kPsdLowerCut = 0.2;
inline constexpr double kPsdUpperCut = 1.0;
// Log-spaced bins on [0.2, 1] for the least-squares slope: 8 bins of 0.087 decades each, so that a few
// hundred fragments (CI tier) still leave >= 3 non-empty bins. The paper does not give its binning. Count.
inline constexpr int kPsdBins = 8;
// Fig. 12: exponential on d in [0.3 d_max, 1.0 d_max]; 10 bins of width 0.1 on [0, 1]. Unit: d / d_max.
inline constexpr double kCoordinationFitLo = 0.3;
inline constexpr double kCoordinationFitHi = 1.0;
inline constexpr int kCoordinationBins = 10;
// A bin's mean coordination from fewer fragments than this is shown but not fitted. Count.
inline constexpr int kCoordinationMinPerBin = 3;
// Figs. 9, 10: "particles that are less than four generations away from the original particle". Count.
inline constexpr int kGenerationLimit = 4;
// Fig. 10: zenith angle bins on [0, 180] degrees (10 degrees each). Count.
inline constexpr int kAnisotropyBins = 18;
// Fig. 9: a contact is strong when f_n > factor x the mean f_n of all grain-grain contacts of the snapshot
// (the strong network of Radjai et al., PRL 80, 61 (1998)); the paper states no threshold. Ratio.
inline constexpr double kStrongForceFactor = 1.0;

// ---------------------------------------------------------------- sizes (Fig. 11)
struct NormalisedSizes {
  stats::Status status = stats::Status::kInvalidInput;
  double d_max_m = stats::kNaN;      // the normalising diameter
  std::vector<double> x;             // d / d_max per fragment (d: circumscribed diameter)
  std::vector<double> volume_m3;     // per fragment (weights of the cumulative volume fraction, Fig. 11(a))
  std::vector<double> coordination;  // FragmentRecord::coordination (walls included), per fragment
};
// d_max_m <= 0: the largest circumscribed diameter in the snapshot (the paper's d_max; grains that never
// break keep it near the original size). Empty: kTooFewPoints; a non-finite or non-positive diameter or a
// negative volume: kInvalidInput / kNonPositive.
NormalisedSizes normalised_sizes(const Snapshot& s, double d_max_m = 0.0);
// Concatenation over realisations (each normalised by its own d_max), as the paper averages 10. Inputs that
// are not kOk are skipped; the result is kOk when at least one was.
NormalisedSizes pool(const std::vector<NormalisedSizes>& parts);

struct PsdOptions {
  double x_min = kPsdLowerCut;
  double x_max = kPsdUpperCut;
  int bins = kPsdBins;
  double confidence = 0.95;
};
struct PsdExponent {
  stats::Status status = stats::Status::kInvalidInput;  // of the least-squares fit, the paper's statistic
  int n_total = 0;                  // all fragments (the density is normalised by this, as Fig. 11(b))
  int n_tail = 0;                   // in [x_min, x_max]
  stats::LogBinnedPowerLawFit lsq;  // alpha = -slope of ln n(d) on ln d over log bins
  stats::PowerLawFit mle;           // Clauset MLE of x^-alpha truncated to [x_min, x_max] (its own status)
};
PsdExponent psd_exponent(const std::vector<double>& x, const PsdOptions& options = {});

// Approach to a steady distribution (Fig. 11(a): "appearing to converge towards a stable size
// distribution"): the two-sample KS distance between the volume-weighted distributions of d/d_max at
// successive loads. Needs >= 3 loads (two distances) else kTooFewPoints.
struct SteadyState {
  stats::Status status = stats::Status::kInvalidInput;
  std::vector<double> ks_distance;  // [k]: between load k and load k + 1
  double first = stats::kNaN;       // ks_distance.front()
  double last = stats::kNaN;        // ks_distance.back()
  bool approaching = false;         // last < first: the distribution changes less at the end
};
SteadyState psd_steady_state(const std::vector<NormalisedSizes>& by_load);

// ---------------------------------------------------------------- coordination (Fig. 12)
struct CoordinationOptions {
  int bins = kCoordinationBins;     // equal bins on [0, 1] of d/d_max (x = 1 in the last one)
  double fit_lo = kCoordinationFitLo;
  double fit_hi = kCoordinationFitHi;
  int min_per_bin = kCoordinationMinPerBin;
  double confidence = 0.95;
};
struct CoordinationProfile {
  stats::Status status = stats::Status::kInvalidInput;  // of the exponential fit
  // Non-empty bins only. centre: the mean d/d_max of the bin's fragments (not the bin's midpoint, so
  // that the fit does not inherit the binning's offset); se_z: standard error of the bin's mean (0 for 1).
  std::vector<double> centre, mean_z, se_z;
  std::vector<int> count;
  std::vector<bool> fitted;          // the bin entered the fit
  stats::ExponentialFit fit;         // <z> = a exp(c d/d_max): fit.amplitude = a, fit.rate = c
};
// x (d/d_max) and z per fragment, same length; x outside [0, 1] is ignored. Bins enter the fit when their
// centre lies in [fit_lo, fit_hi], they hold >= min_per_bin fragments and their mean z > 0; the fit needs
// 3 such bins (else the fit's kTooFewPoints).
CoordinationProfile coordination_profile(const std::vector<double>& x, const std::vector<double>& z,
                                         const CoordinationOptions& options = {});
inline CoordinationProfile coordination_profile(const NormalisedSizes& s, const CoordinationOptions& options = {}) {
  return coordination_profile(s.x, s.coordination, options);
}
// c against the load F (Fig. 12: "c has a linear dependency on the load F"): least squares over the
// pairs where both are finite (needs 3).
stats::LineFit coordination_rate_against_load(const std::vector<double>& load, const std::vector<double>& c,
                                              double confidence = 0.95);
// The number of distinct partners of each fragment (in the order of s.fragments) read from the contact
// records; walls count as partners when include_walls. An alternative to FragmentRecord::coordination
// (which counts walls) for a grain-grain coordination.
std::vector<int> coordination_from_contacts(const Snapshot& s, bool include_walls);

// ---------------------------------------------------------------- contact anisotropy (Fig. 10)
enum class ContactSet : std::uint8_t {
  kAllGrains = 0,    // N1: every grain-grain contact (wall contacts left out: "between all particles")
  kFewGenerations,   // N2: grain-grain contacts whose two grains both have < generation_limit generations
};
const char* to_string(ContactSet s);
bool in_contact_set(const ContactPairRecord& c, ContactSet set, int generation_limit = kGenerationLimit);

// The zenith angle phi = arccos(n_z / |n|) of a contact normal, in degrees on [0, 180] (Sec. III B:
// "phi = cos^-1(z/r) is the zenith angle"; the azimuth is dropped by the axial symmetry). The caption
// of Fig. 10 calls it theta; the text's phi is meant. NaN for a zero or non-finite vector.
double zenith_angle_deg(const Vec3& n);

// P2(cos phi) = (3 cos^2 phi - 1) / 2, the second Legendre polynomial.
double legendre_p2(double cos_phi);

struct AnisotropyOptions {
  int bins = kAnisotropyBins;
  int generation_limit = kGenerationLimit;
  double confidence = 0.95;
};
struct ForceAnisotropy {
  stats::Status status = stats::Status::kInvalidInput;  // kOk when the profile and a_n are both defined
  int contacts = 0;                    // in the set
  double mean_force_N = stats::kNaN;   // over the set
  std::vector<double> phi_deg;         // bin centres, every bin
  std::vector<double> mean_force_N_bin;  // Eq. (5): <f_n>(phi), NaN for an empty bin
  std::vector<double> normalised;      // Eq. (6): <f_n>(phi) / max_phi <f_n>(phi), NaN for an empty bin
  std::vector<int> count;
  // The second-order force anisotropy: f_n = f0 [1 + a_n P2(cos phi)] fitted by least squares over the
  // contacts themselves (one point per contact, no binning), so the number of contacts per direction
  // (~ sin phi) weighs each direction as often as it occurs but does not bias a_n. a_n > 0: forces larger
  // along the loading axis (the vertical chains of Fig. 10(a)); 0: isotropic; < 0: larger sideways.
  // a_n is in [-1, 2] for a non-negative f_n(phi) of this form.
  double f0_N = stats::kNaN;
  double a_n = stats::kNaN;
  double se_a_n = stats::kNaN;         // delta method on slope / intercept
  stats::Interval ci_a_n;              // a_n +- z se_a_n (normal quantile; contacts are many)
  stats::LineFit line;                 // f_n on P2(cos phi)
};
// The contacts may come from several snapshots (pooled realisations). Fewer than 3 contacts in the set:
// kTooFewPoints; a non-finite force or normal: kInvalidInput; all normals at one |cos phi|: kDegenerate
// (the profile is still filled).
ForceAnisotropy force_anisotropy(const std::vector<ContactPairRecord>& contacts, ContactSet set,
                                 const AnisotropyOptions& options = {});

// ---------------------------------------------------------------- force chains (Fig. 9)
struct ForceChainOptions {
  int generation_limit = kGenerationLimit;
  double strong_factor = kStrongForceFactor;
};
struct ForceChains {
  stats::Status status = stats::Status::kInvalidInput;
  int nodes = 0;                   // grains of < generation_limit generations (from the fragment table)
  int strong_edges = 0;            // strong grain-grain contacts between two of them
  int bottom_links = 0;            // strong contacts of those grains with the bottom plate
  int top_links = 0;               // ... with the top plate
  double threshold_N = stats::kNaN;  // strong_factor x the mean f_n of all grain-grain contacts
  bool spans = false;              // a path of strong contacts joins the bottom and the top plate
  int spanning_cluster = 0;        // grains in the plates' common component (0 when it does not span)
  // Largest set of grains joined by strong grain-grain contacts (plates not used as links, so that the
  // plates do not merge separate chains; a grain without a strong contact is a cluster of 1).
  int largest_cluster = 0;
  double largest_cluster_fraction = stats::kNaN;  // largest_cluster / nodes
};
// Needs at least one grain-grain contact (for the threshold) and one grain in the set (kTooFewPoints).
ForceChains force_chains(const Snapshot& s, const ForceChainOptions& options = {});

// ---------------------------------------------------------------- mechanics (Fig. 8)
struct Mechanics {
  stats::Status status = stats::Status::kInvalidInput;  // kOk: a loading series and a start height
  bool fractured = false;                    // the record has a first break
  double first_fracture_load_N = stats::kNaN;  // applied load at the first break (series, interpolated in t)
  double first_fracture_u_z_m = stats::kNaN;
  double first_fracture_strain = stats::kNaN;  // u_z / start height
  double final_load_N = stats::kNaN;
  double final_u_z_m = stats::kNaN;
  double start_height_m = stats::kNaN;       // plate height when loading began (RunRecord::plate_start_height_m)
  double final_strain = stats::kNaN;         // final u_z / start height (the paper: 7.6 cm -> 0.25)
};
// From the time series and first_break of one record. No series: kTooFewPoints; no start height:
// kDegenerate. Without a break the fracture fields stay NaN (fractured = false) and the status is kOk.
Mechanics mechanics(const RunRecord& r);

// Linear interpolation of a series column at time t (clamped to the first / last row); NaN when empty.
double interpolate_series(const std::vector<TimeRow>& series, double t_s, double TimeRow::*column);

}  // namespace crush::validation::packed_bed
