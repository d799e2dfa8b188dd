// Scene file reader and writer. The key table below is the one place that says which keys exist, what
// type each has and which values each accepts; the reader, the TOML/JSON writers and the "did you mean"
// suggestions all walk it.
//
// Value rules (why: a value outside them is a typo or makes no physical sense, so it is refused with
// its key and value rather than silently clamped):
//
//   key                                 type            accepted
//   name                                string          non-empty, one line
//   seed                                integer         >= 0 (TOML integers are signed 64-bit)
//   units                               string          "si" only (every key is in SI)
//   include                             string          file only, top level, one level deep
//   grain.shape                         enum            random_hull | cube | box
//   grain.vertices                      integer         >= 4 (a solid needs four points)
//   grain.half_axes                     [a, b, c]       each finite and > 0
//   grain.size_m, grain.density         number          finite and > 0
//   grain.size_spread                   number          in [0, 1) (a size factor 1 +- spread stays > 0)
//   grain.count                         integer         >= 1
//   grain.placement                     enum            centre | random | stack | explicit
//   grain.positions                     [[x,y,z], ...]  each finite; at most grain.count entries;
//                                                       placement "explicit" needs exactly grain.count
//   grain.initial_velocity              [x, y, z]       finite
//   grain.random_orientation            boolean
//   container.bottom_plate, .cylinder   boolean
//   container.cylinder_radius_m         number          finite and > 0
//   container.friction_cylinder         number          finite and >= 0
//   container.friction_plate            number          finite; < 0 means "use solver.friction"
//   container.gravity                   [x, y, z]       finite (zero allowed)
//   loading.mode                        enum            none | displacement | force
//   loading.rate                        number          finite and >= 0 (m/s or N/s)
//   loading.plate_mass_kg               number          finite and > 0
//   loading.machine_stiffness           number          finite; <= 0 means a purely kinematic plate (N/m)
//   loading.h0_m                        number          finite; <= 0 means "gap_m above the deposit"
//   loading.gap_m                       number          finite and >= 0
//   loading.force_offset_N              number          finite
//   time.dt                             number          finite and > 0
//   time.theta                          number          in [0.5, 1] (Moreau-Jean stability)
//   time.max_time                       number          > 0 (inf allowed: no limit)
//   time.max_steps                      integer         any; < 0 means no limit
//   deposition.enabled                  boolean
//   deposition.max_time                 number          finite and >= 0
//   deposition.kinetic_energy_per_grain number          finite and >= 0
//   deposition.settle_steps             integer         >= 1
//   deposition.dt                       number          finite and >= 0 (0 = time.dt)
//   deposition.gs_tolerance             number          finite and >= 0 (0 = solver.gs_tolerance)
//   deposition.gs_max_iterations        integer         >= 0 (0 = solver.gs_max_iterations)
//   breakage.enabled                    boolean
//   breakage.rule                       string          one of breakage_rule_names()
//   breakage.sigma_C/_T/_S, breakage.d0 number          finite and > 0
//   breakage.weibull_m                  number          finite and > 0
//   breakage.pf                         number          in (0, 1) (Weibull needs 0 < P_f < 1)
//   breakage.beta                       number          finite and >= 0
//   breakage.diameter                   enum            circumscribed (smallest enclosing sphere, the paper) | centroid
//   breakage.lever                      enum            contact (x_contact - x_centre) | branch (centre to centre)
//   breakage.min_volume_m3              number          finite and >= 0
//   breakage.max_generation             integer         any; < 0 means no cap
//   breakage.rigid_velocity_inheritance boolean
//   stop.h_m, stop.force_N              number          finite; <= 0 means off
//   stop.kinetic_energy_J               number          finite; <= 0 means off
//   stop.first_break                    boolean
//   stop.min_time                       number          finite and >= 0
//   output.timeseries_every             integer         >= 1
//   output.snapshot_h_m                 [numbers]       each finite and > 0
//   output.snapshot_force_N             [numbers]       each finite and > 0
//   output.vtk_every                    integer         >= 0 (0 = off)
//   output.checkpoint_every             integer         >= 0 (0 = off)
//   output.export_fclib                 boolean         the friction-contact problems to DIR/fclib/
//   output.export_fclib_steps           [integers]      each >= 0 (empty: the last step only)
//   solver.friction                     number          finite and >= 0
//   solver.gs_tolerance                 number          finite and > 0
//   solver.gs_max_iterations            integer         >= 1
//   solver.contact_margin               number          finite and >= 0 (fraction of d)
//   solver.brute_force_pairs            boolean
//   solver.warm_start                   boolean
//   solver.threads                      integer         >= 1
//   solver.overlap_recovery             number          in [0, 1]
//
// Numbers accept TOML integers too (dt = 1 is 1.0); integer keys refuse floats (vertices = 30.0).
#include "app/io/scene_file.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include <toml++/toml.h>

#include "solver/breakage/breakage_rule.h"

namespace crush::io {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- formatting

// The shortest %.{15,16,17}g form that reads back to the same double; TOML float syntax.
std::string toml_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"') out += "\\\"";
    else if (ch == '\\') out += "\\\\";
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else out += ch;
  }
  return out + "\"";
}

std::string toml_vec3(const Vec3& v) {
  return "[" + toml_double(v.x()) + ", " + toml_double(v.y()) + ", " + toml_double(v.z()) + "]";
}

nlohmann::json json_double(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json json_vec3(const Vec3& v) { return {json_double(v.x()), json_double(v.y()), json_double(v.z())}; }

// The value in compact TOML on one line: strings in double quotes, arrays as [a, b, c].
std::string show(const toml::node& n) {
  if (const auto* v = n.as_string()) return toml_string(v->get());
  if (const auto* v = n.as_integer()) return std::to_string(v->get());
  if (const auto* v = n.as_floating_point()) return toml_double(v->get());
  if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + show((*a)[i]);
    return out + "]";
  }
  if (n.is_table()) return "{...}";
  std::ostringstream os;
  os << toml::node_view<const toml::node>{&n};
  std::string s = os.str();
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

// ---------------------------------------------------------------- errors

struct Source {
  std::string prefix;  // "scene data/x.toml", "--set 'time.dt=-1'"
};

[[noreturn]] void fail(const Source& src, const std::string& msg) { throw SceneError(src.prefix + ": " + msg); }

[[noreturn]] void fail_value(const Source& src, const std::string& key, const toml::node& n, const std::string& why) {
  fail(src, "key '" + key + "' = " + show(n) + ": " + why);
}

// ---------------------------------------------------------------- value readers

enum class Range {
  kFinite,         // any finite number
  kPositive,       // finite and > 0
  kNonNegative,    // finite and >= 0
  kPositiveOrInf,  // > 0, inf allowed
  kTheta,          // [0.5, 1]
  kOpenUnit,       // (0, 1)
  kUnitInterval,   // [0, 1]
  kHalfOpenUnit,   // [0, 1)
};

const char* describe(Range r) {
  switch (r) {
    case Range::kFinite: return "must be finite";
    case Range::kPositive: return "must be finite and > 0";
    case Range::kNonNegative: return "must be finite and >= 0";
    case Range::kPositiveOrInf: return "must be > 0 (inf allowed)";
    case Range::kTheta: return "must be in [0.5, 1]";
    case Range::kOpenUnit: return "must be in (0, 1)";
    case Range::kUnitInterval: return "must be in [0, 1]";
    case Range::kHalfOpenUnit: return "must be in [0, 1)";
  }
  return "out of range";
}

bool in_range(double v, Range r) {
  if (std::isnan(v)) return false;
  switch (r) {
    case Range::kFinite: return std::isfinite(v);
    case Range::kPositive: return std::isfinite(v) && v > 0.0;
    case Range::kNonNegative: return std::isfinite(v) && v >= 0.0;
    case Range::kPositiveOrInf: return v > 0.0;
    case Range::kTheta: return v >= 0.5 && v <= 1.0;
    case Range::kOpenUnit: return v > 0.0 && v < 1.0;
    case Range::kUnitInterval: return v >= 0.0 && v <= 1.0;
    case Range::kHalfOpenUnit: return v >= 0.0 && v < 1.0;
  }
  return false;
}

// A number (integer or float) or nothing.
bool number_of(const toml::node& n, double& out) {
  if (const auto* f = n.as_floating_point()) {
    out = f->get();
    return true;
  }
  if (const auto* i = n.as_integer()) {
    out = static_cast<double>(i->get());
    return true;
  }
  return false;
}

double read_number(const toml::node& n, Range r, const Source& src, const std::string& key) {
  double v = 0.0;
  if (!number_of(n, v)) fail_value(src, key, n, "expected a number");
  if (!in_range(v, r)) fail_value(src, key, n, describe(r));
  return v;
}

std::int64_t read_integer(const toml::node& n, std::int64_t lo, std::int64_t hi, const Source& src,
                          const std::string& key) {
  const auto* i = n.as_integer();
  if (!i) fail_value(src, key, n, "expected an integer");
  const std::int64_t v = i->get();
  if (v < lo || v > hi) {
    if (lo == std::numeric_limits<std::int64_t>::min()) fail_value(src, key, n, "must be <= " + std::to_string(hi));
    if (hi == std::numeric_limits<std::int64_t>::max() || hi == INT_MAX)
      fail_value(src, key, n, "must be an integer >= " + std::to_string(lo));
    fail_value(src, key, n, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

Vec3 read_vec3(const toml::node& n, Range r, const Source& src, const std::string& key) {
  const auto* a = n.as_array();
  if (!a || a->size() != 3) fail_value(src, key, n, "expected an array of 3 numbers [x, y, z]");
  Vec3 v;
  for (std::size_t k = 0; k < 3; ++k) {
    double x = 0.0;
    if (!number_of((*a)[k], x)) fail_value(src, key, n, "expected an array of 3 numbers [x, y, z]");
    if (!in_range(x, r)) fail_value(src, key, n, describe(r));
    v[static_cast<Eigen::Index>(k)] = x;
  }
  return v;
}

// ---------------------------------------------------------------- the key table

struct Key {
  std::string name;  // dotted
  std::string rule;  // one line, for documentation
  bool is_string = false;
  std::function<void(Scene&, const toml::node&, const Source&)> read;
  std::function<std::string(const Scene&)> to_toml;
  std::function<nlohmann::json(const Scene&)> to_json;
};

#define CRUSH_ACC(path) [](auto& s) -> auto& { return s.path; }

template <class F>
Key number_key(const char* name, F acc, Range r) {
  Key k;
  k.name = name;
  k.rule = std::string("number, ") + describe(r);
  const std::string key = name;
  k.read = [acc, r, key](Scene& s, const toml::node& n, const Source& src) { acc(s) = read_number(n, r, src, key); };
  k.to_toml = [acc](const Scene& s) { return toml_double(acc(s)); };
  k.to_json = [acc](const Scene& s) { return json_double(acc(s)); };
  return k;
}

template <class F>
Key integer_key(const char* name, F acc, std::int64_t lo, std::int64_t hi, const char* rule) {
  Key k;
  k.name = name;
  k.rule = std::string("integer, ") + rule;
  const std::string key = name;
  k.read = [acc, lo, hi, key](Scene& s, const toml::node& n, const Source& src) {
    using T = std::decay_t<decltype(acc(s))>;
    acc(s) = static_cast<T>(read_integer(n, lo, hi, src, key));
  };
  k.to_toml = [acc](const Scene& s) { return std::to_string(acc(s)); };
  k.to_json = [acc](const Scene& s) { return nlohmann::json(acc(s)); };
  return k;
}

template <class F>
Key bool_key(const char* name, F acc) {
  Key k;
  k.name = name;
  k.rule = "boolean";
  const std::string key = name;
  k.read = [acc, key](Scene& s, const toml::node& n, const Source& src) {
    const auto* b = n.as_boolean();
    if (!b) fail_value(src, key, n, "expected a boolean (true or false)");
    acc(s) = b->get();
  };
  k.to_toml = [acc](const Scene& s) { return std::string(acc(s) ? "true" : "false"); };
  k.to_json = [acc](const Scene& s) { return nlohmann::json(static_cast<bool>(acc(s))); };
  return k;
}

template <class F, class E>
Key enum_key(const char* name, F acc, std::vector<std::pair<std::string, E>> values) {
  Key k;
  k.name = name;
  k.is_string = true;
  std::string list;
  for (const auto& [text, v] : values) list += (list.empty() ? "" : ", ") + ("\"" + text + "\"");
  k.rule = "one of " + list;
  const std::string key = name;
  k.read = [acc, values, list, key](Scene& s, const toml::node& n, const Source& src) {
    const auto* str = n.as_string();
    if (!str) fail_value(src, key, n, "expected a string, one of " + list);
    for (const auto& [text, v] : values)
      if (str->get() == text) {
        acc(s) = v;
        return;
      }
    fail_value(src, key, n, "must be one of " + list);
  };
  auto name_of = [acc, values](const Scene& s) {
    for (const auto& [text, v] : values)
      if (acc(s) == v) return text;
    return std::string("?");
  };
  k.to_toml = [name_of](const Scene& s) { return toml_string(name_of(s)); };
  k.to_json = [name_of](const Scene& s) { return nlohmann::json(name_of(s)); };
  return k;
}

template <class F>
Key vec3_key(const char* name, F acc, Range r) {
  Key k;
  k.name = name;
  k.rule = std::string("[x, y, z], each ") + describe(r);
  const std::string key = name;
  k.read = [acc, r, key](Scene& s, const toml::node& n, const Source& src) { acc(s) = read_vec3(n, r, src, key); };
  k.to_toml = [acc](const Scene& s) { return toml_vec3(acc(s)); };
  k.to_json = [acc](const Scene& s) { return json_vec3(acc(s)); };
  return k;
}

template <class F>
Key number_list_key(const char* name, F acc, Range r) {
  Key k;
  k.name = name;
  k.rule = std::string("array of numbers, each ") + describe(r);
  const std::string key = name;
  k.read = [acc, r, key](Scene& s, const toml::node& n, const Source& src) {
    const auto* a = n.as_array();
    if (!a) fail_value(src, key, n, "expected an array of numbers");
    std::vector<double> out;
    for (const toml::node& e : *a) {
      double x = 0.0;
      if (!number_of(e, x)) fail_value(src, key, n, "expected an array of numbers");
      if (!in_range(x, r)) fail_value(src, key, n, std::string("each value ") + describe(r));
      out.push_back(x);
    }
    acc(s) = out;
  };
  k.to_toml = [acc](const Scene& s) {
    std::string t = "[";
    for (std::size_t i = 0; i < acc(s).size(); ++i) t += (i ? ", " : "") + toml_double(acc(s)[i]);
    return t + "]";
  };
  k.to_json = [acc](const Scene& s) {
    nlohmann::json j = nlohmann::json::array();
    for (double x : acc(s)) j.push_back(json_double(x));
    return j;
  };
  return k;
}

std::vector<Key> make_keys() {
  using I64 = std::int64_t;
  constexpr I64 kAnyInt = std::numeric_limits<I64>::min();
  constexpr I64 kMaxI64 = std::numeric_limits<I64>::max();
  std::vector<Key> keys;
  // Top level.
  {
    Key k;
    k.name = "name";
    k.rule = "string, non-empty";
    k.is_string = true;
    k.read = [](Scene& s, const toml::node& n, const Source& src) {
      const auto* str = n.as_string();
      if (!str) fail_value(src, "name", n, "expected a string");
      if (str->get().empty() || str->get().find_first_of("\r\n") != std::string::npos)
        fail_value(src, "name", n, "must be a non-empty single line");
      s.name = str->get();
    };
    k.to_toml = [](const Scene& s) { return toml_string(s.name); };
    k.to_json = [](const Scene& s) { return nlohmann::json(s.name); };
    keys.push_back(k);
  }
  {
    Key k;
    k.name = "seed";
    k.rule = "integer, >= 0";
    k.read = [](Scene& s, const toml::node& n, const Source& src) {
      s.seed = static_cast<std::uint64_t>(read_integer(n, 0, kMaxI64, src, "seed"));
    };
    k.to_toml = [](const Scene& s) { return std::to_string(s.seed); };
    k.to_json = [](const Scene& s) { return nlohmann::json(s.seed); };
    keys.push_back(k);
  }
  {
    Key k;
    k.name = "units";
    k.rule = "string, \"si\" only";
    k.is_string = true;
    k.read = [](Scene&, const toml::node& n, const Source& src) {
      const auto* str = n.as_string();
      if (!str) fail_value(src, "units", n, "expected a string (\"si\")");
      if (str->get() != "si")
        fail_value(src, "units", n, "must be \"si\" (every length in m, mass in kg, time in s, force in N)");
    };
    k.to_toml = [](const Scene&) { return std::string("\"si\""); };
    k.to_json = [](const Scene&) { return nlohmann::json("si"); };
    keys.push_back(k);
  }
  // [grain]
  keys.push_back(enum_key("grain.shape", CRUSH_ACC(grain.shape),
                          std::vector<std::pair<std::string, GrainShape>>{{"random_hull", GrainShape::kRandomHull},
                                                                          {"cube", GrainShape::kCube},
                                                                          {"box", GrainShape::kBox}}));
  keys.push_back(integer_key("grain.vertices", CRUSH_ACC(grain.vertices), 4, INT_MAX, ">= 4"));
  keys.push_back(vec3_key("grain.half_axes", CRUSH_ACC(grain.half_axes), Range::kPositive));
  keys.push_back(number_key("grain.size_m", CRUSH_ACC(grain.size_m), Range::kPositive));
  keys.push_back(number_key("grain.size_spread", CRUSH_ACC(grain.size_spread), Range::kHalfOpenUnit));
  keys.push_back(number_key("grain.density", CRUSH_ACC(grain.density), Range::kPositive));
  keys.push_back(integer_key("grain.count", CRUSH_ACC(grain.count), 1, INT_MAX, ">= 1"));
  keys.push_back(enum_key("grain.placement", CRUSH_ACC(grain.placement),
                          std::vector<std::pair<std::string, Placement>>{{"centre", Placement::kCentre},
                                                                         {"random", Placement::kRandom},
                                                                         {"stack", Placement::kStack},
                                                                         {"explicit", Placement::kExplicit}}));
  {
    Key k;
    k.name = "grain.positions";
    k.rule = "array of [x, y, z], each finite";
    k.read = [](Scene& s, const toml::node& n, const Source& src) {
      const auto* a = n.as_array();
      if (!a) fail_value(src, "grain.positions", n, "expected an array of [x, y, z] arrays");
      std::vector<Vec3> out;
      for (const toml::node& e : *a) {
        const auto* p = e.as_array();
        if (!p || p->size() != 3) fail_value(src, "grain.positions", n, "expected an array of [x, y, z] arrays");
        Vec3 v;
        for (std::size_t k2 = 0; k2 < 3; ++k2) {
          double x = 0.0;
          if (!number_of((*p)[k2], x)) fail_value(src, "grain.positions", n, "expected an array of [x, y, z] arrays");
          if (!std::isfinite(x)) fail_value(src, "grain.positions", n, "each coordinate must be finite");
          v[static_cast<Eigen::Index>(k2)] = x;
        }
        out.push_back(v);
      }
      s.grain.positions = out;
    };
    k.to_toml = [](const Scene& s) {
      std::string t = "[";
      for (std::size_t i = 0; i < s.grain.positions.size(); ++i) t += (i ? ", " : "") + toml_vec3(s.grain.positions[i]);
      return t + "]";
    };
    k.to_json = [](const Scene& s) {
      nlohmann::json j = nlohmann::json::array();
      for (const Vec3& p : s.grain.positions) j.push_back(json_vec3(p));
      return j;
    };
    keys.push_back(k);
  }
  keys.push_back(vec3_key("grain.initial_velocity", CRUSH_ACC(grain.initial_velocity), Range::kFinite));
  keys.push_back(bool_key("grain.random_orientation", CRUSH_ACC(grain.random_orientation)));
  // [container]
  keys.push_back(bool_key("container.bottom_plate", CRUSH_ACC(container.bottom_plate)));
  keys.push_back(bool_key("container.cylinder", CRUSH_ACC(container.cylinder)));
  keys.push_back(number_key("container.cylinder_radius_m", CRUSH_ACC(container.cylinder_radius_m), Range::kPositive));
  keys.push_back(number_key("container.friction_cylinder", CRUSH_ACC(container.friction_cylinder), Range::kNonNegative));
  keys.push_back(number_key("container.friction_plate", CRUSH_ACC(container.friction_plate), Range::kFinite));
  keys.push_back(vec3_key("container.gravity", CRUSH_ACC(container.gravity), Range::kFinite));
  // [loading]
  keys.push_back(enum_key("loading.mode", CRUSH_ACC(loading.mode),
                          std::vector<std::pair<std::string, LoadingMode>>{{"none", LoadingMode::kNone},
                                                                           {"displacement", LoadingMode::kDisplacement},
                                                                           {"force", LoadingMode::kForce}}));
  keys.push_back(number_key("loading.rate", CRUSH_ACC(loading.rate), Range::kNonNegative));
  keys.push_back(number_key("loading.plate_mass_kg", CRUSH_ACC(loading.plate_mass_kg), Range::kPositive));
  keys.push_back(number_key("loading.machine_stiffness", CRUSH_ACC(loading.machine_stiffness), Range::kFinite));
  keys.push_back(number_key("loading.h0_m", CRUSH_ACC(loading.h0_m), Range::kFinite));
  keys.push_back(number_key("loading.gap_m", CRUSH_ACC(loading.gap_m), Range::kNonNegative));
  keys.push_back(number_key("loading.force_offset_N", CRUSH_ACC(loading.force_offset_N), Range::kFinite));
  // [time]
  keys.push_back(number_key("time.dt", CRUSH_ACC(time.dt), Range::kPositive));
  keys.push_back(number_key("time.theta", CRUSH_ACC(time.theta), Range::kTheta));
  keys.push_back(number_key("time.max_time", CRUSH_ACC(time.max_time), Range::kPositiveOrInf));
  keys.push_back(integer_key("time.max_steps", CRUSH_ACC(time.max_steps), kAnyInt, kMaxI64, "< 0 = no limit"));
  // [deposition]
  keys.push_back(bool_key("deposition.enabled", CRUSH_ACC(deposition.enabled)));
  keys.push_back(number_key("deposition.max_time", CRUSH_ACC(deposition.max_time), Range::kNonNegative));
  keys.push_back(number_key("deposition.kinetic_energy_per_grain", CRUSH_ACC(deposition.kinetic_energy_per_grain),
                            Range::kNonNegative));
  keys.push_back(integer_key("deposition.settle_steps", CRUSH_ACC(deposition.settle_steps), 1, INT_MAX, ">= 1"));
  keys.push_back(number_key("deposition.dt", CRUSH_ACC(deposition.dt), Range::kNonNegative));
  keys.push_back(number_key("deposition.gs_tolerance", CRUSH_ACC(deposition.gs_tolerance), Range::kNonNegative));
  keys.push_back(integer_key("deposition.gs_max_iterations", CRUSH_ACC(deposition.gs_max_iterations), 0, INT_MAX,
                             ">= 0 (0 = solver.gs_max_iterations)"));
  // [breakage]
  keys.push_back(bool_key("breakage.enabled", CRUSH_ACC(breakage.enabled)));
  {
    Key k;
    k.name = "breakage.rule";
    k.is_string = true;
    std::string list;
    for (const std::string& r : breakage_rule_names()) list += (list.empty() ? "" : ", ") + r;
    k.rule = "string, one of: " + list;
    k.read = [list](Scene& s, const toml::node& n, const Source& src) {
      const auto* str = n.as_string();
      if (!str) fail_value(src, "breakage.rule", n, "expected a string (rules: " + list + ")");
      const auto names = breakage_rule_names();
      if (std::find(names.begin(), names.end(), str->get()) == names.end())
        fail_value(src, "breakage.rule", n, "unknown breakage rule (rules: " + list + ")");
      s.breakage.rule = str->get();
    };
    k.to_toml = [](const Scene& s) { return toml_string(s.breakage.rule); };
    k.to_json = [](const Scene& s) { return nlohmann::json(s.breakage.rule); };
    keys.push_back(k);
  }
  keys.push_back(number_key("breakage.sigma_C", CRUSH_ACC(breakage.sigma_C), Range::kPositive));
  keys.push_back(number_key("breakage.sigma_T", CRUSH_ACC(breakage.sigma_T), Range::kPositive));
  keys.push_back(number_key("breakage.sigma_S", CRUSH_ACC(breakage.sigma_S), Range::kPositive));
  keys.push_back(number_key("breakage.d0", CRUSH_ACC(breakage.d0), Range::kPositive));
  keys.push_back(number_key("breakage.weibull_m", CRUSH_ACC(breakage.weibull_m), Range::kPositive));
  keys.push_back(number_key("breakage.pf", CRUSH_ACC(breakage.pf), Range::kOpenUnit));
  keys.push_back(number_key("breakage.beta", CRUSH_ACC(breakage.beta), Range::kNonNegative));
  keys.push_back(enum_key("breakage.diameter", CRUSH_ACC(breakage.diameter),
                          std::vector<std::pair<std::string, GrainDiameter>>{
                              {"circumscribed", GrainDiameter::kCircumscribed}, {"centroid", GrainDiameter::kCentroid}}));
  keys.push_back(enum_key("breakage.lever", CRUSH_ACC(breakage.lever),
                          std::vector<std::pair<std::string, StressLever>>{{"contact", StressLever::kContact},
                                                                           {"branch", StressLever::kBranch}}));
  keys.push_back(number_key("breakage.min_volume_m3", CRUSH_ACC(breakage.min_volume_m3), Range::kNonNegative));
  keys.push_back(integer_key("breakage.max_generation", CRUSH_ACC(breakage.max_generation), INT_MIN, INT_MAX,
                             "< 0 = no cap"));
  keys.push_back(bool_key("breakage.rigid_velocity_inheritance", CRUSH_ACC(breakage.rigid_velocity_inheritance)));
  // [stop]
  keys.push_back(number_key("stop.h_m", CRUSH_ACC(stop.h_m), Range::kFinite));
  keys.push_back(number_key("stop.force_N", CRUSH_ACC(stop.force_N), Range::kFinite));
  keys.push_back(bool_key("stop.first_break", CRUSH_ACC(stop.first_break)));
  keys.push_back(number_key("stop.kinetic_energy_J", CRUSH_ACC(stop.kinetic_energy_J), Range::kFinite));
  keys.push_back(number_key("stop.min_time", CRUSH_ACC(stop.min_time), Range::kNonNegative));
  // [output]
  keys.push_back(integer_key("output.timeseries_every", CRUSH_ACC(output.timeseries_every), 1, INT_MAX, ">= 1"));
  keys.push_back(number_list_key("output.snapshot_h_m", CRUSH_ACC(output.snapshot_h_m), Range::kPositive));
  keys.push_back(number_list_key("output.snapshot_force_N", CRUSH_ACC(output.snapshot_force_N), Range::kPositive));
  keys.push_back(integer_key("output.vtk_every", CRUSH_ACC(output.vtk_every), 0, INT_MAX, ">= 0 (0 = off)"));
  keys.push_back(integer_key("output.checkpoint_every", CRUSH_ACC(output.checkpoint_every), 0, INT_MAX,
                             ">= 0 (0 = off)"));
  keys.push_back(bool_key("output.export_fclib", CRUSH_ACC(output.export_fclib)));
  {
    Key k;
    k.name = "output.export_fclib_steps";
    k.rule = "array of integers, each >= 0";
    k.read = [](Scene& s, const toml::node& n, const Source& src) {
      const auto* a = n.as_array();
      if (!a) fail_value(src, "output.export_fclib_steps", n, "expected an array of integers");
      std::vector<std::int64_t> out;
      for (const toml::node& e : *a) {
        const auto* i = e.as_integer();
        if (!i) fail_value(src, "output.export_fclib_steps", n, "expected an array of integers");
        if (i->get() < 0) fail_value(src, "output.export_fclib_steps", n, "each step must be >= 0");
        out.push_back(i->get());
      }
      s.output.export_fclib_steps = out;
    };
    k.to_toml = [](const Scene& s) {
      std::string t = "[";
      for (std::size_t i = 0; i < s.output.export_fclib_steps.size(); ++i)
        t += (i ? ", " : "") + std::to_string(s.output.export_fclib_steps[i]);
      return t + "]";
    };
    k.to_json = [](const Scene& s) { return nlohmann::json(s.output.export_fclib_steps); };
    keys.push_back(k);
  }
  // [solver]
  keys.push_back(number_key("solver.friction", CRUSH_ACC(solver.friction), Range::kNonNegative));
  keys.push_back(number_key("solver.gs_tolerance", CRUSH_ACC(solver.gs_tolerance), Range::kPositive));
  keys.push_back(integer_key("solver.gs_max_iterations", CRUSH_ACC(solver.gs_max_iterations), 1, INT_MAX, ">= 1"));
  keys.push_back(number_key("solver.contact_margin", CRUSH_ACC(solver.contact_margin), Range::kNonNegative));
  keys.push_back(bool_key("solver.brute_force_pairs", CRUSH_ACC(solver.brute_force_pairs)));
  keys.push_back(bool_key("solver.warm_start", CRUSH_ACC(solver.warm_start)));
  keys.push_back(integer_key("solver.threads", CRUSH_ACC(solver.threads), 1, INT_MAX, ">= 1"));
  keys.push_back(number_key("solver.overlap_recovery", CRUSH_ACC(solver.overlap_recovery), Range::kUnitInterval));
  return keys;
}

#undef CRUSH_ACC

const std::vector<Key>& all_keys() {
  static const std::vector<Key> keys = make_keys();
  return keys;
}

const Key* find_key(const std::string& name) {
  for (const Key& k : all_keys())
    if (k.name == name) return &k;
  return nullptr;
}

const std::vector<std::string>& section_names() {
  static const std::vector<std::string> names = {"grain", "container", "loading", "time", "deposition",
                                                 "breakage", "stop", "output", "solver"};
  return names;
}

bool is_section(const std::string& s) {
  const auto& n = section_names();
  return std::find(n.begin(), n.end(), s) != n.end();
}

std::string leaf_of(const std::string& dotted) {
  const auto dot = dotted.rfind('.');
  return dot == std::string::npos ? dotted : dotted.substr(dot + 1);
}

std::string unknown_key_message(const std::string& name) {
  std::string best;
  int best_d = INT_MAX;
  for (const Key& k : all_keys()) {
    const int d = edit_distance(name, k.name);
    if (d < best_d) {
      best_d = d;
      best = k.name;
    }
  }
  std::string msg = "unknown key '" + name + "'";
  const int limit = std::max(2, static_cast<int>(name.size()) / 3);
  if (best_d <= limit) return msg + " (did you mean '" + best + "'?)";
  // Right leaf in the wrong table (time.friction -> solver.friction).
  for (const Key& k : all_keys())
    if (leaf_of(k.name) == leaf_of(name)) return msg + " (did you mean '" + k.name + "'?)";
  return msg;
}

void apply_key(Scene& scene, const std::string& name, const toml::node& value, const Source& src) {
  const Key* k = find_key(name);
  if (!k) fail(src, unknown_key_message(name));
  k->read(scene, value, src);
}

// Applies every key of a parsed document (include excluded: the caller has resolved it).
void apply_table(Scene& scene, const toml::table& root, const Source& src) {
  for (auto&& [key, node] : root) {
    const std::string top(key.str());
    if (top == "include") continue;
    if (is_section(top)) {
      const auto* tbl = node.as_table();
      if (!tbl) fail_value(src, top, node, "expected a table [" + top + "]");
      for (auto&& [sub, value] : *tbl) apply_key(scene, top + "." + std::string(sub.str()), value, src);
    } else {
      apply_key(scene, top, node, src);
    }
  }
}

toml::table parse_toml(const std::string& text, const Source& src, const std::string& path_for_toml) {
  try {
    return toml::parse(text, path_for_toml);
  } catch (const toml::parse_error& e) {
    std::string desc(e.description());
    for (char& c : desc)
      if (c == '\n' || c == '\r') c = ' ';
    fail(src, "TOML syntax error at line " + std::to_string(e.source().begin.line) + ", column " +
                  std::to_string(e.source().begin.column) + ": " + desc);
  }
}

std::string read_text(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw SceneError(what + " '" + path + "' not found");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SceneError(what + " '" + path + "' cannot be read");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

void apply_scene_toml(Scene& scene, const std::string& text, const std::string& source, const std::string& base_dir,
                      bool allow_include) {
  const Source src{source};
  const toml::table root = parse_toml(text, src, source);
  if (const toml::node* inc = root.get("include")) {
    const auto* str = inc->as_string();
    if (!str) fail_value(src, "include", *inc, "expected a string (a path relative to this file)");
    if (!allow_include) fail_value(src, "include", *inc, "nested include is not supported (one level only)");
    if (base_dir.empty()) fail_value(src, "include", *inc, "include is not allowed here");
    const fs::path inc_path = fs::path(base_dir) / str->get();
    std::error_code ec;
    if (!fs::is_regular_file(inc_path, ec))
      fail_value(src, "include", *inc, "scene file '" + inc_path.string() + "' not found");
    const std::string inc_text = read_text(inc_path.string(), "scene file");
    apply_scene_toml(scene, inc_text, "scene " + inc_path.string() + " (included from " + source + ")",
                     inc_path.parent_path().string(), false);
  }
  apply_table(scene, root, src);
}

Scene load_scene_file(const std::string& path) {
  const std::string text = read_text(path, "scene file");
  Scene scene;
  std::string dir = fs::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  apply_scene_toml(scene, text, "scene " + path, dir, true);
  return scene;
}

void apply_override(Scene& scene, const std::string& assignment) {
  const Source src{"--set '" + assignment + "'"};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail(src, "expected key=value (e.g. --set time.dt=1e-4)");
  std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  while (!key.empty() && key.back() == ' ') key.pop_back();
  while (!key.empty() && key.front() == ' ') key.erase(key.begin());
  if (key == "include") fail(src, "include is only allowed in a scene file");
  const Key* k = find_key(key);
  if (!k) fail(src, unknown_key_message(key));
  // The value as a TOML literal; if it is not one (a bare word), it is a string.
  toml::table doc;
  bool parsed = false;
  try {
    doc = toml::parse("v = " + value + "\n");
    parsed = doc.size() == 1 && doc.get("v") != nullptr;
  } catch (const toml::parse_error&) {
    parsed = false;
  }
  if (!parsed || (k->is_string && !doc.get("v")->is_string())) {
    toml::value<std::string> str(value);
    k->read(scene, str, src);
    return;
  }
  k->read(scene, *doc.get("v"), src);
}

void validate_scene(const Scene& s, const std::string& source) {
  const Source src{source};
  const std::size_t n_pos = s.grain.positions.size();
  if (s.grain.placement == Placement::kExplicit && n_pos != static_cast<std::size_t>(s.grain.count))
    fail(src, "key 'grain.positions' has " + std::to_string(n_pos) + " entries: placement \"explicit\" needs " +
                  "grain.count = " + std::to_string(s.grain.count));
  if (n_pos > static_cast<std::size_t>(s.grain.count))
    fail(src, "key 'grain.positions' has " + std::to_string(n_pos) + " entries, more than grain.count = " +
                  std::to_string(s.grain.count));
  if (s.loading.mode == LoadingMode::kNone && (s.stop.h_m > 0.0 || s.stop.force_N > 0.0))
    fail(src, std::string("key 'loading.mode' = \"none\": stop.") + (s.stop.h_m > 0.0 ? "h_m" : "force_N") +
                  " needs a top plate (loading.mode \"displacement\" or \"force\")");
}

Scene resolve_scene(const std::string& path, const std::vector<std::string>& overrides, const std::uint64_t* seed) {
  Scene s = load_scene_file(path);
  for (const std::string& o : overrides) apply_override(s, o);
  if (seed) s.seed = *seed;
  validate_scene(s, "scene " + path);
  return s;
}

std::string scene_to_toml(const Scene& scene) {
  std::string out = "# resolved crushbench scene (all keys, SI units)\n";
  std::string section;
  for (const Key& k : all_keys()) {
    const auto dot = k.name.find('.');
    const std::string sec = dot == std::string::npos ? "" : k.name.substr(0, dot);
    if (sec != section) {
      out += "\n[" + sec + "]\n";
      section = sec;
    }
    out += leaf_of(k.name) + " = " + k.to_toml(scene) + "\n";
  }
  return out;
}

nlohmann::json scene_to_json(const Scene& scene) {
  nlohmann::json j = nlohmann::json::object();
  for (const Key& k : all_keys()) {
    const auto dot = k.name.find('.');
    if (dot == std::string::npos) j[k.name] = k.to_json(scene);
    else j[k.name.substr(0, dot)][k.name.substr(dot + 1)] = k.to_json(scene);
  }
  return j;
}

std::vector<SceneKeyDoc> scene_keys() {
  std::vector<SceneKeyDoc> out;
  for (const Key& k : all_keys()) out.push_back({k.name, k.rule});
  return out;
}

}  // namespace crush::io
