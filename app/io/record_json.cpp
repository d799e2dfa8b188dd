#include "app/io/record_json.h"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <vector>

namespace crush::io {

using nlohmann::json;
using validation::RunRecord;
using validation::Snapshot;
using validation::TimeRow;

const char* to_string(RecordJsonStatus s) {
  switch (s) {
    case RecordJsonStatus::kOk: return "ok";
    case RecordJsonStatus::kParseError: return "parse_error";
    case RecordJsonStatus::kMissingKey: return "missing_key";
    case RecordJsonStatus::kWrongType: return "wrong_type";
    case RecordJsonStatus::kBadValue: return "bad_value";
    case RecordJsonStatus::kColumnLength: return "column_length";
  }
  return "unknown";
}

namespace {

constexpr const char* kNanPrefix = "nan:";
constexpr std::size_t kNanHexDigits = 16;  // 64 bits

std::uint64_t bits_of(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

double double_of(std::uint64_t b) {
  double v = 0.0;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace

json exact_double_to_json(double v) {
  if (std::isfinite(v)) return json(v);
  if (std::isinf(v)) return json(v > 0 ? "inf" : "-inf");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%016" PRIx64, kNanPrefix, bits_of(v));
  return json(buf);
}

RecordJsonStatus exact_double_from_json(const json& j, double& out) {
  if (j.is_number()) {
    out = j.get<double>();
    return RecordJsonStatus::kOk;
  }
  if (!j.is_string()) return RecordJsonStatus::kWrongType;
  const std::string& s = j.get_ref<const std::string&>();
  if (s == "inf") {
    out = std::numeric_limits<double>::infinity();
    return RecordJsonStatus::kOk;
  }
  if (s == "-inf") {
    out = -std::numeric_limits<double>::infinity();
    return RecordJsonStatus::kOk;
  }
  const std::size_t prefix = std::strlen(kNanPrefix);
  if (s.size() != prefix + kNanHexDigits || s.compare(0, prefix, kNanPrefix) != 0) return RecordJsonStatus::kBadValue;
  std::uint64_t b = 0;
  for (std::size_t i = prefix; i < s.size(); ++i) {
    const char c = s[i];
    int digit = 0;
    if (c >= '0' && c <= '9') digit = c - '0';
    else if (c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F') digit = c - 'A' + 10;
    else return RecordJsonStatus::kBadValue;
    b = (b << 4) | static_cast<std::uint64_t>(digit);
  }
  const double v = double_of(b);
  if (!std::isnan(v)) return RecordJsonStatus::kBadValue;  // finite values are written as numbers
  out = v;
  return RecordJsonStatus::kOk;
}

namespace {

// ---------------------------------------------------------------- column tables
// A table is written as one JSON array per field; the field lists below are the single place where a
// row type's columns are named, for writing and reading alike.
template <class Row>
struct DoubleColumn {
  const char* key;
  double (*get)(const Row&);
  void (*set)(Row&, double);
};
template <class Row>
struct IntColumn {
  const char* key;
  std::int64_t (*get)(const Row&);
  void (*set)(Row&, std::int64_t);
  std::int64_t lo, hi;  // the field's range (int fields: the range of int)
};

constexpr std::int64_t kIntLo = std::numeric_limits<int>::min();
constexpr std::int64_t kIntHi = std::numeric_limits<int>::max();
constexpr std::int64_t kInt64Lo = std::numeric_limits<std::int64_t>::min();
constexpr std::int64_t kInt64Hi = std::numeric_limits<std::int64_t>::max();

// clang-format off
const std::vector<DoubleColumn<TimeRow>> kSeriesDoubles = {
  {"t_s", [](const TimeRow& r) { return r.t_s; }, [](TimeRow& r, double v) { r.t_s = v; }},
  {"u_z_m", [](const TimeRow& r) { return r.u_z_m; }, [](TimeRow& r, double v) { r.u_z_m = v; }},
  {"h_m", [](const TimeRow& r) { return r.h_m; }, [](TimeRow& r, double v) { r.h_m = v; }},
  {"top_force_N", [](const TimeRow& r) { return r.top_force_N; }, [](TimeRow& r, double v) { r.top_force_N = v; }},
  {"load_N", [](const TimeRow& r) { return r.load_N; }, [](TimeRow& r, double v) { r.load_N = v; }},
  {"fracture_area_m2", [](const TimeRow& r) { return r.fracture_area_m2; },
                       [](TimeRow& r, double v) { r.fracture_area_m2 = v; }},
  {"kinetic_energy_J", [](const TimeRow& r) { return r.kinetic_energy_J; },
                       [](TimeRow& r, double v) { r.kinetic_energy_J = v; }},
};
const std::vector<IntColumn<TimeRow>> kSeriesInts = {
  {"grains", [](const TimeRow& r) -> std::int64_t { return r.grains; },
             [](TimeRow& r, std::int64_t v) { r.grains = static_cast<int>(v); }, kIntLo, kIntHi},
  {"contacts", [](const TimeRow& r) -> std::int64_t { return r.contacts; },
               [](TimeRow& r, std::int64_t v) { r.contacts = static_cast<int>(v); }, kIntLo, kIntHi},
  {"gs_iterations", [](const TimeRow& r) -> std::int64_t { return r.gs_iterations; },
                    [](TimeRow& r, std::int64_t v) { r.gs_iterations = static_cast<int>(v); }, kIntLo, kIntHi},
};

const std::vector<DoubleColumn<FragmentRecord>> kFragmentDoubles = {
  {"volume_m3", [](const FragmentRecord& r) { return r.volume_m3; },
                [](FragmentRecord& r, double v) { r.volume_m3 = v; }},
  {"diameter_m", [](const FragmentRecord& r) { return r.diameter_m; },
                 [](FragmentRecord& r, double v) { r.diameter_m = v; }},
  {"eq_diameter_m", [](const FragmentRecord& r) { return r.eq_diameter_m; },
                    [](FragmentRecord& r, double v) { r.eq_diameter_m = v; }},
  {"x_m", [](const FragmentRecord& r) { return r.position.x(); }, [](FragmentRecord& r, double v) { r.position.x() = v; }},
  {"y_m", [](const FragmentRecord& r) { return r.position.y(); }, [](FragmentRecord& r, double v) { r.position.y() = v; }},
  {"z_m", [](const FragmentRecord& r) { return r.position.z(); }, [](FragmentRecord& r, double v) { r.position.z() = v; }},
};
const std::vector<IntColumn<FragmentRecord>> kFragmentInts = {
  {"id", [](const FragmentRecord& r) -> std::int64_t { return r.id; },
         [](FragmentRecord& r, std::int64_t v) { r.id = v; }, kInt64Lo, kInt64Hi},
  {"generation", [](const FragmentRecord& r) -> std::int64_t { return r.generation; },
                 [](FragmentRecord& r, std::int64_t v) { r.generation = static_cast<int>(v); }, kIntLo, kIntHi},
  {"coordination", [](const FragmentRecord& r) -> std::int64_t { return r.coordination; },
                   [](FragmentRecord& r, std::int64_t v) { r.coordination = static_cast<int>(v); }, kIntLo, kIntHi},
};

const std::vector<DoubleColumn<ContactPairRecord>> kContactDoubles = {
  {"nx", [](const ContactPairRecord& r) { return r.normal.x(); }, [](ContactPairRecord& r, double v) { r.normal.x() = v; }},
  {"ny", [](const ContactPairRecord& r) { return r.normal.y(); }, [](ContactPairRecord& r, double v) { r.normal.y() = v; }},
  {"nz", [](const ContactPairRecord& r) { return r.normal.z(); }, [](ContactPairRecord& r, double v) { r.normal.z() = v; }},
  {"normal_force_N", [](const ContactPairRecord& r) { return r.normal_force_N; },
                     [](ContactPairRecord& r, double v) { r.normal_force_N = v; }},
  {"px_m", [](const ContactPairRecord& r) { return r.point.x(); }, [](ContactPairRecord& r, double v) { r.point.x() = v; }},
  {"py_m", [](const ContactPairRecord& r) { return r.point.y(); }, [](ContactPairRecord& r, double v) { r.point.y() = v; }},
  {"pz_m", [](const ContactPairRecord& r) { return r.point.z(); }, [](ContactPairRecord& r, double v) { r.point.z() = v; }},
};
const std::vector<IntColumn<ContactPairRecord>> kContactInts = {
  {"id_a", [](const ContactPairRecord& r) -> std::int64_t { return r.id_a; },
           [](ContactPairRecord& r, std::int64_t v) { r.id_a = v; }, kInt64Lo, kInt64Hi},
  {"id_b", [](const ContactPairRecord& r) -> std::int64_t { return r.id_b; },
           [](ContactPairRecord& r, std::int64_t v) { r.id_b = v; }, kInt64Lo, kInt64Hi},
  {"generation_a", [](const ContactPairRecord& r) -> std::int64_t { return r.generation_a; },
                   [](ContactPairRecord& r, std::int64_t v) { r.generation_a = static_cast<int>(v); }, kIntLo, kIntHi},
  {"generation_b", [](const ContactPairRecord& r) -> std::int64_t { return r.generation_b; },
                   [](ContactPairRecord& r, std::int64_t v) { r.generation_b = static_cast<int>(v); }, kIntLo, kIntHi},
};
// clang-format on

template <class Row>
json table_to_json(const std::vector<Row>& rows, const std::vector<DoubleColumn<Row>>& doubles,
                   const std::vector<IntColumn<Row>>& ints) {
  json t = json::object();
  for (const auto& c : doubles) {
    json col = json::array();
    for (const Row& r : rows) col.push_back(exact_double_to_json(c.get(r)));
    t[c.key] = std::move(col);
  }
  for (const auto& c : ints) {
    json col = json::array();
    for (const Row& r : rows) col.push_back(c.get(r));
    t[c.key] = std::move(col);
  }
  return t;
}

// Reads JSON with a path for error messages; the first failure wins.
class Reader {
 public:
  explicit Reader(std::string& why) : why_(why) {}
  RecordJsonStatus status() const { return status_; }
  bool ok() const { return status_ == RecordJsonStatus::kOk; }

  bool fail(RecordJsonStatus s, const std::string& path, const std::string& what) {
    if (ok()) {
      status_ = s;
      why_ = path + ": " + what;
    }
    return false;
  }

  const json* member(const json& obj, const char* key, const std::string& path) {
    if (!obj.is_object()) {
      fail(RecordJsonStatus::kWrongType, path, "not an object");
      return nullptr;
    }
    const auto it = obj.find(key);
    if (it == obj.end()) {
      fail(RecordJsonStatus::kMissingKey, join(path, key), "missing");
      return nullptr;
    }
    return &*it;
  }

  bool to_double(const json& j, const std::string& path, double& out) {
    const RecordJsonStatus s = exact_double_from_json(j, out);
    if (s == RecordJsonStatus::kOk) return true;
    return fail(s, path, s == RecordJsonStatus::kWrongType ? "not a number" : "not a number, inf, -inf or nan:<hex bits>");
  }

  bool to_int(const json& j, const std::string& path, std::int64_t lo, std::int64_t hi, std::int64_t& out) {
    if (j.is_number_unsigned()) {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) return fail(RecordJsonStatus::kWrongType, path, "integer out of range");
      out = static_cast<std::int64_t>(u);
    } else if (j.is_number_integer()) {
      out = j.get<std::int64_t>();
    } else {
      return fail(RecordJsonStatus::kWrongType, path, "not an integer");
    }
    if (out < lo || out > hi) return fail(RecordJsonStatus::kWrongType, path, "integer out of range");
    return true;
  }

  bool get_double(const json& obj, const char* key, const std::string& path, double& out) {
    const json* j = member(obj, key, path);
    return j && to_double(*j, join(path, key), out);
  }
  bool get_int(const json& obj, const char* key, const std::string& path, std::int64_t lo, std::int64_t hi,
               std::int64_t& out) {
    const json* j = member(obj, key, path);
    return j && to_int(*j, join(path, key), lo, hi, out);
  }
  bool get_int32(const json& obj, const char* key, const std::string& path, int& out) {
    std::int64_t v = 0;
    if (!get_int(obj, key, path, kIntLo, kIntHi, v)) return false;
    out = static_cast<int>(v);
    return true;
  }
  bool get_uint64(const json& obj, const char* key, const std::string& path, std::uint64_t& out) {
    const json* j = member(obj, key, path);
    if (!j) return false;
    if (j->is_number_unsigned()) out = j->get<std::uint64_t>();
    else if (j->is_number_integer() && j->get<std::int64_t>() >= 0) out = static_cast<std::uint64_t>(j->get<std::int64_t>());
    else return fail(RecordJsonStatus::kWrongType, join(path, key), "not an unsigned integer");
    return true;
  }
  bool get_bool(const json& obj, const char* key, const std::string& path, bool& out) {
    const json* j = member(obj, key, path);
    if (!j) return false;
    if (!j->is_boolean()) return fail(RecordJsonStatus::kWrongType, join(path, key), "not true/false");
    out = j->get<bool>();
    return true;
  }
  bool get_string(const json& obj, const char* key, const std::string& path, std::string& out) {
    const json* j = member(obj, key, path);
    if (!j) return false;
    if (!j->is_string()) return fail(RecordJsonStatus::kWrongType, join(path, key), "not a string");
    out = j->get<std::string>();
    return true;
  }
  // An enum stored as its to_string name: every value of the underlying byte is tried, so a new
  // enumerator needs no change here.
  template <class Enum>
  bool get_enum(const json& obj, const char* key, const std::string& path, Enum& out) {
    std::string name;
    if (!get_string(obj, key, path, name)) return false;
    for (int v = 0; v <= std::numeric_limits<std::uint8_t>::max(); ++v) {
      const Enum e = static_cast<Enum>(v);
      if (name == to_string(e)) {
        out = e;
        return true;
      }
    }
    return fail(RecordJsonStatus::kBadValue, join(path, key), "'" + name + "' names no value");
  }

  template <class Row>
  bool get_table(const json& obj, const char* key, const std::string& path, const std::vector<DoubleColumn<Row>>& doubles,
                 const std::vector<IntColumn<Row>>& ints, std::vector<Row>& rows) {
    const json* t = member(obj, key, path);
    if (!t) return false;
    const std::string tp = join(path, key);
    bool sized = false;
    auto column = [&](const char* col_key) -> const json* {
      const json* c = member(*t, col_key, tp);
      if (!c) return nullptr;
      if (!c->is_array()) {
        fail(RecordJsonStatus::kWrongType, join(tp, col_key), "not an array");
        return nullptr;
      }
      if (!sized) {
        rows.assign(c->size(), Row{});
        sized = true;
      } else if (c->size() != rows.size()) {
        fail(RecordJsonStatus::kColumnLength, join(tp, col_key),
             std::to_string(c->size()) + " values, the table has " + std::to_string(rows.size()) + " rows");
        return nullptr;
      }
      return c;
    };
    for (const auto& c : doubles) {
      const json* col = column(c.key);
      if (!col) return false;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        double v = 0.0;
        if (!to_double((*col)[i], index(join(tp, c.key), i), v)) return false;
        c.set(rows[i], v);
      }
    }
    for (const auto& c : ints) {
      const json* col = column(c.key);
      if (!col) return false;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        std::int64_t v = 0;
        if (!to_int((*col)[i], index(join(tp, c.key), i), c.lo, c.hi, v)) return false;
        c.set(rows[i], v);
      }
    }
    return true;
  }

  static std::string join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }
  static std::string index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

 private:
  std::string& why_;
  RecordJsonStatus status_ = RecordJsonStatus::kOk;
};

json break_to_json(const BreakEvent& e) {
  return {{"time_s", exact_double_to_json(e.time_s)},
          {"step", e.step},
          {"parent_id", e.parent_id},
          {"generation", e.generation},
          {"mode", to_string(e.mode)},
          {"sigma_eff_Pa", exact_double_to_json(e.sigma_eff_Pa)},
          {"sigma_critical_Pa", exact_double_to_json(e.sigma_critical_Pa)},
          {"sigma_zz_Pa", exact_double_to_json(e.sigma_zz_Pa)},
          {"diameter_m", exact_double_to_json(e.diameter_m)},
          {"top_force_N", exact_double_to_json(e.top_force_N)},
          {"cut_area_m2", exact_double_to_json(e.cut_area_m2)},
          {"split_done", e.split_done},
          {"split_status", to_string(e.split_status)}};
}

bool break_from_json(Reader& rd, const json& j, const std::string& p, BreakEvent& e) {
  return rd.get_double(j, "time_s", p, e.time_s) && rd.get_int(j, "step", p, kInt64Lo, kInt64Hi, e.step) &&
         rd.get_int(j, "parent_id", p, kInt64Lo, kInt64Hi, e.parent_id) &&
         rd.get_int32(j, "generation", p, e.generation) && rd.get_enum(j, "mode", p, e.mode) &&
         rd.get_double(j, "sigma_eff_Pa", p, e.sigma_eff_Pa) &&
         rd.get_double(j, "sigma_critical_Pa", p, e.sigma_critical_Pa) &&
         rd.get_double(j, "sigma_zz_Pa", p, e.sigma_zz_Pa) && rd.get_double(j, "diameter_m", p, e.diameter_m) &&
         rd.get_double(j, "top_force_N", p, e.top_force_N) && rd.get_double(j, "cut_area_m2", p, e.cut_area_m2) &&
         rd.get_bool(j, "split_done", p, e.split_done) && rd.get_enum(j, "split_status", p, e.split_status);
}

json snapshot_to_json(const Snapshot& s) {
  return {{"tag", s.tag},
          {"h_m", exact_double_to_json(s.h_m)},
          {"load_N", exact_double_to_json(s.load_N)},
          {"u_z_m", exact_double_to_json(s.u_z_m)},
          {"t_s", exact_double_to_json(s.t_s)},
          {"fragments", table_to_json(s.fragments, kFragmentDoubles, kFragmentInts)},
          {"contacts", table_to_json(s.contacts, kContactDoubles, kContactInts)}};
}

bool snapshot_from_json(Reader& rd, const json& j, const std::string& p, Snapshot& s) {
  return rd.get_string(j, "tag", p, s.tag) && rd.get_double(j, "h_m", p, s.h_m) &&
         rd.get_double(j, "load_N", p, s.load_N) && rd.get_double(j, "u_z_m", p, s.u_z_m) &&
         rd.get_double(j, "t_s", p, s.t_s) &&
         rd.get_table(j, "fragments", p, kFragmentDoubles, kFragmentInts, s.fragments) &&
         rd.get_table(j, "contacts", p, kContactDoubles, kContactInts, s.contacts);
}

}  // namespace

json record_to_json(const RunRecord& r) {
  json snapshots = json::array();
  for (const Snapshot& s : r.snapshots) snapshots.push_back(snapshot_to_json(s));
  return {{"seed", r.seed},
          {"status", r.status},
          {"ok", r.ok},
          {"error", r.error},
          {"initial_diameter_m", exact_double_to_json(r.initial_diameter_m)},
          {"initial_volume_m3", exact_double_to_json(r.initial_volume_m3)},
          {"plate_start_height_m", exact_double_to_json(r.plate_start_height_m)},
          {"first_break", r.first_break ? break_to_json(*r.first_break) : json(nullptr)},
          {"series", table_to_json(r.series, kSeriesDoubles, kSeriesInts)},
          {"snapshots", std::move(snapshots)},
          {"wall_time_s", exact_double_to_json(r.wall_time_s)},
          {"steps", r.steps},
          {"unconverged_steps", r.unconverged_steps},
          {"capped_steps", r.capped_steps},
          {"stalled_steps", r.stalled_steps},
          {"failed_steps", r.failed_steps},
          {"mean_gs_iterations", exact_double_to_json(r.mean_gs_iterations)},
          {"mean_newton_iterations", exact_double_to_json(r.mean_newton_iterations)},
          {"max_residual", exact_double_to_json(r.max_residual)},
          {"breaks", r.breaks},
          {"fracture_area_m2", exact_double_to_json(r.fracture_area_m2)},
          {"final_grains", r.final_grains},
          {"final_u_z_m", exact_double_to_json(r.final_u_z_m)}};
}

RecordJsonStatus record_from_json(const json& j, RunRecord& out, std::string& why) {
  Reader rd(why);
  out = RunRecord{};
  const std::string p;  // the record itself is the root of the paths
  if (!j.is_object()) {
    rd.fail(RecordJsonStatus::kWrongType, "record", "not an object");
    return rd.status();
  }
  const bool scalars =
      rd.get_uint64(j, "seed", p, out.seed) && rd.get_string(j, "status", p, out.status) &&
      rd.get_bool(j, "ok", p, out.ok) && rd.get_string(j, "error", p, out.error) &&
      rd.get_double(j, "initial_diameter_m", p, out.initial_diameter_m) &&
      rd.get_double(j, "initial_volume_m3", p, out.initial_volume_m3) &&
      rd.get_double(j, "plate_start_height_m", p, out.plate_start_height_m) &&
      rd.get_double(j, "wall_time_s", p, out.wall_time_s) &&
      rd.get_int(j, "steps", p, kInt64Lo, kInt64Hi, out.steps) &&
      rd.get_int(j, "unconverged_steps", p, kInt64Lo, kInt64Hi, out.unconverged_steps) &&
      rd.get_int(j, "capped_steps", p, kInt64Lo, kInt64Hi, out.capped_steps) &&
      rd.get_int(j, "stalled_steps", p, kInt64Lo, kInt64Hi, out.stalled_steps) &&
      rd.get_int(j, "failed_steps", p, kInt64Lo, kInt64Hi, out.failed_steps) &&
      rd.get_double(j, "mean_gs_iterations", p, out.mean_gs_iterations) &&
      rd.get_double(j, "mean_newton_iterations", p, out.mean_newton_iterations) &&
      rd.get_double(j, "max_residual", p, out.max_residual) && rd.get_int32(j, "breaks", p, out.breaks) &&
      rd.get_double(j, "fracture_area_m2", p, out.fracture_area_m2) &&
      rd.get_int32(j, "final_grains", p, out.final_grains) && rd.get_double(j, "final_u_z_m", p, out.final_u_z_m);
  if (!scalars) return rd.status();

  const json* fb = rd.member(j, "first_break", p);
  if (!fb) return rd.status();
  if (!fb->is_null()) {
    BreakEvent e;
    if (!break_from_json(rd, *fb, "first_break", e)) return rd.status();
    out.first_break = e;
  }
  if (!rd.get_table(j, "series", p, kSeriesDoubles, kSeriesInts, out.series)) return rd.status();

  const json* snaps = rd.member(j, "snapshots", p);
  if (!snaps) return rd.status();
  if (!snaps->is_array()) {
    rd.fail(RecordJsonStatus::kWrongType, "snapshots", "not an array");
    return rd.status();
  }
  out.snapshots.resize(snaps->size());
  for (std::size_t i = 0; i < snaps->size(); ++i)
    if (!snapshot_from_json(rd, (*snaps)[i], Reader::index("snapshots", i), out.snapshots[i])) return rd.status();
  return rd.status();
}

RecordJsonStatus record_from_json_text(const std::string& text, RunRecord& out, std::string& why) {
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    why = "record: not valid JSON";
    return RecordJsonStatus::kParseError;
  }
  return record_from_json(j, out, why);
}

}  // namespace crush::io
