#include "solver/breakage/breakage_status.h"

namespace crush {

const char* to_string(BreakageStatus s) {
  switch (s) {
    case BreakageStatus::kOk: return "ok";
    case BreakageStatus::kInvalidVolume: return "invalid_volume";
    case BreakageStatus::kInvalidTimeStep: return "invalid_time_step";
    case BreakageStatus::kNonFiniteInput: return "non_finite_input";
    case BreakageStatus::kInvalidProbability: return "invalid_probability";
    case BreakageStatus::kInvalidDiameter: return "invalid_diameter";
    case BreakageStatus::kInvalidReferenceDiameter: return "invalid_reference_diameter";
    case BreakageStatus::kInvalidModulus: return "invalid_modulus";
    case BreakageStatus::kInvalidStrength: return "invalid_strength";
    case BreakageStatus::kUnsortedPrincipalStresses: return "unsorted_principal_stresses";
    case BreakageStatus::kInvalidBeta: return "invalid_beta";
    case BreakageStatus::kInvalidShape: return "invalid_shape";
    case BreakageStatus::kZeroStress: return "zero_stress";
    case BreakageStatus::kCancellingNormals: return "cancelling_normals";
    case BreakageStatus::kSplitRefused: return "split_refused";
    case BreakageStatus::kInvalidGeneration: return "invalid_generation";
    case BreakageStatus::kUnknownRule: return "unknown_rule";
    case BreakageStatus::kStrengthNotSampled: return "strength_not_sampled";
    case BreakageStatus::kUnknownRuleParameter: return "unknown_rule_parameter";
    case BreakageStatus::kInvalidRuleParameter: return "invalid_rule_parameter";
    case BreakageStatus::kSliverFragment: return "sliver_fragment";
    case BreakageStatus::kEmptyFragmentCell: return "empty_fragment_cell";
    case BreakageStatus::kCellsDoNotTile: return "cells_do_not_tile";
  }
  return "unknown";
}

}  // namespace crush
