// The named outcomes of every breakage call (stress, Weibull strength, failure check, split plane, split,
// rule registry). One enum for the module so that a BreakDecision can pass any of them on unchanged.
#pragma once

#include <cstdint>

namespace crush {

enum class BreakageStatus : std::uint8_t {
  kOk = 0,
  // Input validation (grain stress).
  kInvalidVolume,              // V <= 0 or not finite
  kInvalidTimeStep,            // dt <= 0 or not finite (F_c = impulse / dt)
  kNonFiniteInput,             // NaN/inf in a contact point, force, centroid or stress tensor
  // Weibull strength, Eq. (4), and Mohr-Coulomb parameters.
  kInvalidProbability,         // P_f outside the open interval (0, 1)
  kInvalidDiameter,            // d <= 0 or not finite
  kInvalidReferenceDiameter,   // d0 <= 0 or not finite
  kInvalidModulus,             // Weibull modulus m <= 0 or not finite
  kInvalidStrength,            // sigma_C, sigma_T or sigma_S <= 0 or not finite
  kUnsortedPrincipalStresses,  // principal stresses not in the order sigma1 >= sigma2 >= sigma3
  // Split plane.
  kInvalidBeta,                // beta < 0 or not finite (lambda^beta would exceed 1: extrapolation, not a blend)
  kInvalidShape,               // grain extents or volume not positive (lambda = a / c undefined), empty polyhedron
  kZeroStress,                 // all principal stresses exactly zero: no stress direction
  kCancellingNormals,          // lambda^beta n_sigma + (1 - lambda^beta) n_long is (near) the zero vector
  // Split of a grain.
  kSplitRefused,               // split_by_plane refused; its SplitStatus says why
  kInvalidGeneration,          // negative generation count
  // Rules.
  kUnknownRule,                // make_breakage_rule: no rule of that name
  kStrengthNotSampled,         // random_pf: decide() on a grain whose P_f was never drawn (init_grain not called)
  kUnknownRuleParameter,       // make_breakage_rule: a parameter the rule does not declare
  kInvalidRuleParameter,       // make_breakage_rule: a rule parameter outside its declared range (or its rule's checks)
  // Multi-fragment events (fragment_grain).
  kSliverFragment,             // a fragment's volume <= tol::kSliverVolumeRel of the parent's: the event is refused
  kEmptyFragmentCell,          // a cell of the decision holds no part of the grain: the event is refused
  kCellsDoNotTile,             // the fragments' volumes do not add up to the parent's (cells overlap or leave gaps)
};

// The last enumerator (a new status goes before this line's target and becomes it).
inline constexpr BreakageStatus kLastBreakageStatus = BreakageStatus::kCellsDoNotTile;

const char* to_string(BreakageStatus s);

}  // namespace crush
