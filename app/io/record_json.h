// RunRecord <-> JSON, exact: record_from_json(record_to_json(r)) gives r back bit for bit (wall time
// included). Used by the ensemble runner to carry records between MPI ranks and by `crushbench ensemble`
// for DIR/ensemble.json, so the merged file of an MPI run equals the one of a serial run.
//
// Doubles: finite values are JSON numbers (nlohmann writes the shortest text that reads back to the same
// double, and reads with strtod, which rounds correctly; -0.0 stays -0.0); JSON has no inf/nan, so
// those are strings: "inf", "-inf", and "nan:<16 hex digits of the IEEE-754 bits>" (keeps sign and payload).
//
// Layout (compact: tables are columns, one array per field):
//   {"seed", "status", "ok", "error", "initial_diameter_m", "initial_volume_m3", "plate_start_height_m",
//    "first_break": null | {"time_s", "step", "parent_id", "generation", "mode", "sigma_eff_Pa",
//                           "sigma_critical_Pa", "sigma_zz_Pa", "diameter_m", "top_force_N", "cut_area_m2",
//                           "split_done", "split_status"},
//    "series": {"t_s": [...], "u_z_m", "h_m", "top_force_N", "load_N", "fracture_area_m2",
//               "kinetic_energy_J", "grains", "contacts", "gs_iterations"},
//    "snapshots": [{"tag", "h_m", "load_N", "u_z_m", "t_s",
//                   "fragments": {"id", "generation", "volume_m3", "diameter_m", "eq_diameter_m",
//                                 "coordination", "x_m", "y_m", "z_m"},
//                   "contacts": {"id_a", "id_b", "nx", "ny", "nz", "normal_force_N", "generation_a",
//                                "generation_b", "px_m", "py_m", "pz_m"}}],
//    "wall_time_s", "steps", "unconverged_steps", "capped_steps", "stalled_steps", "failed_steps",
//    "mean_gs_iterations", "mean_newton_iterations", "max_residual", "breaks", "fracture_area_m2",
//    "final_grains", "final_u_z_m"}
// Enums (mode, split_status) are their to_string names. Keys not listed are ignored on reading (the
// ensemble file adds "index").
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "validation/ensemble.h"

namespace crush::io {

enum class RecordJsonStatus : std::uint8_t {
  kOk = 0,
  kParseError,   // the text is not JSON
  kMissingKey,   // a required key is absent
  kWrongType,    // a value of the wrong JSON type, or an integer out of its field's range
  kBadValue,     // a string that names no enum value / no double ("nan:..." malformed)
  kColumnLength, // the columns of one table differ in length
};
const char* to_string(RecordJsonStatus s);

// One double, exactly (see the top of this file).
nlohmann::json exact_double_to_json(double v);
// kOk, kWrongType (not a number or string) or kBadValue (a string that is no inf/-inf/nan:<hex>).
RecordJsonStatus exact_double_from_json(const nlohmann::json& j, double& out);

nlohmann::json record_to_json(const validation::RunRecord& record);

// Reads a record; on failure `why` names the key path ("snapshots[2].fragments.id: ...") and `out` is
// left in an unspecified state.
RecordJsonStatus record_from_json(const nlohmann::json& j, validation::RunRecord& out, std::string& why);

// The same from text (kParseError for text that is not JSON).
RecordJsonStatus record_from_json_text(const std::string& text, validation::RunRecord& out, std::string& why);

}  // namespace crush::io
