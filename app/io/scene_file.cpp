// Scene file reader and writer. The key table below (make_keys) is the one place that says which keys exist,
// what type each has, which values each accepts, its unit and its meaning; the reader, the TOML/JSON
// writers, the "did you mean" suggestions and the documentation (`crushbench keys`, docs/scene_keys.md)
// all walk it. The defaults are not here: they are the Scene struct's (solver/scene/scene.h).
//
// Value rules (why: a value outside them is a typo or makes no physical sense, so it is refused with its
// key and value rather than silently clamped). Numbers accept TOML integers too (dt = 1 is 1.0); integer
// keys refuse floats (vertices = 30.0).
#include "app/io/scene_file.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// The values a range accepts, in words (the documentation's "accepted" column).
std::string accepted_values(Range r) {
  switch (r) {
    case Range::kFinite: return "finite";
    case Range::kPositive: return "finite and > 0";
    case Range::kNonNegative: return "finite and >= 0";
    case Range::kPositiveOrInf: return "> 0 (inf allowed)";
    case Range::kTheta: return "in [0.5, 1]";
    case Range::kOpenUnit: return "in (0, 1)";
    case Range::kUnitInterval: return "in [0, 1]";
    case Range::kHalfOpenUnit: return "in [0, 1)";
  }
  return "?";
}

std::string describe(Range r) { return "must be " + accepted_values(r); }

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

// [breakage.params] entries: "breakage.params.<name>", each a finite number; which names and ranges are
// allowed is the scene's rule's declaration, checked by validate_scene once the rule is known.
constexpr const char* kRuleParamsPrefix = "breakage.params.";

void read_rule_parameter(Scene& s, const std::string& name, const toml::node& n, const Source& src) {
  const std::string key = kRuleParamsPrefix + name;
  double v = 0.0;
  if (!number_of(n, v)) fail_value(src, key, n, "expected a number");
  if (!std::isfinite(v)) fail_value(src, key, n, "must be finite");
  s.breakage.params[name] = v;
}

// A TOML key: bare when it can be, quoted otherwise.
std::string toml_key(const std::string& name) {
  const bool bare = !name.empty() && name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                                             "0123456789_-") == std::string::npos;
  return bare ? name : toml_string(name);
}

struct Key {
  std::string name;      // dotted
  std::string type;      // for the documentation: number, integer, boolean, string, [x, y, z], ...
  std::string accepted;  // the values the reader accepts, in words
  std::string unit;      // SI unit; "-" for a pure number or a flag
  std::string meaning;   // one line
  bool is_string = false;
  std::function<void(Scene&, const toml::node&, const Source&)> read;
  std::function<bool(const Scene&)> omit;  // set: the resolved TOML and JSON leave the key out when it says so
  std::function<std::string(const Scene&)> to_toml;
  std::function<nlohmann::json(const Scene&)> to_json;
};

#define CRUSH_ACC(path) [](auto& s) -> auto& { return s.path; }

Key described(Key k, const char* type, std::string accepted, const char* unit, const char* meaning) {
  k.type = type;
  k.accepted = std::move(accepted);
  k.unit = unit;
  k.meaning = meaning;
  return k;
}

template <class F>
Key number_key(const char* name, F acc, Range r, const char* unit, const char* meaning) {
  Key k;
  k.name = name;
  const std::string key = name;
  k.read = [acc, r, key](Scene& s, const toml::node& n, const Source& src) { acc(s) = read_number(n, r, src, key); };
  k.to_toml = [acc](const Scene& s) { return toml_double(acc(s)); };
  k.to_json = [acc](const Scene& s) { return json_double(acc(s)); };
  return described(k, "number", accepted_values(r), unit, meaning);
}

std::string integer_range_text(std::int64_t lo, std::int64_t hi) {
  const bool no_lo = lo == std::numeric_limits<std::int64_t>::min() || lo == INT_MIN;
  const bool no_hi = hi == std::numeric_limits<std::int64_t>::max() || hi == INT_MAX;
  if (no_lo && no_hi) return "any";
  if (no_hi) return ">= " + std::to_string(lo);
  if (no_lo) return "<= " + std::to_string(hi);
  return "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

template <class F>
Key integer_key(const char* name, F acc, std::int64_t lo, std::int64_t hi, const char* unit, const char* meaning) {
  Key k;
  k.name = name;
  const std::string key = name;
  k.read = [acc, lo, hi, key](Scene& s, const toml::node& n, const Source& src) {
    using T = std::decay_t<decltype(acc(s))>;
    acc(s) = static_cast<T>(read_integer(n, lo, hi, src, key));
  };
  k.to_toml = [acc](const Scene& s) { return std::to_string(acc(s)); };
  k.to_json = [acc](const Scene& s) { return nlohmann::json(acc(s)); };
  return described(k, "integer", integer_range_text(lo, hi), unit, meaning);
}

template <class F>
Key bool_key(const char* name, F acc, const char* meaning) {
  Key k;
  k.name = name;
  const std::string key = name;
  k.read = [acc, key](Scene& s, const toml::node& n, const Source& src) {
    const auto* b = n.as_boolean();
    if (!b) fail_value(src, key, n, "expected a boolean (true or false)");
    acc(s) = b->get();
  };
  k.to_toml = [acc](const Scene& s) { return std::string(acc(s) ? "true" : "false"); };
  k.to_json = [acc](const Scene& s) { return nlohmann::json(static_cast<bool>(acc(s))); };
  return described(k, "boolean", "true, false", "-", meaning);
}

template <class F, class E>
Key enum_key(const char* name, F acc, std::vector<std::pair<std::string, E>> values, const char* meaning) {
  Key k;
  k.name = name;
  k.is_string = true;
  std::string list;
  for (const auto& [text, v] : values) list += (list.empty() ? "" : ", ") + ("\"" + text + "\"");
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
  return described(k, "string", "one of " + list, "-", meaning);
}

template <class F>
Key vec3_key(const char* name, F acc, Range r, const char* unit, const char* meaning) {
  Key k;
  k.name = name;
  const std::string key = name;
  k.read = [acc, r, key](Scene& s, const toml::node& n, const Source& src) { acc(s) = read_vec3(n, r, src, key); };
  k.to_toml = [acc](const Scene& s) { return toml_vec3(acc(s)); };
  k.to_json = [acc](const Scene& s) { return json_vec3(acc(s)); };
  return described(k, "[x, y, z]", "each " + accepted_values(r), unit, meaning);
}

template <class F>
Key number_list_key(const char* name, F acc, Range r, const char* unit, const char* meaning) {
  Key k;
  k.name = name;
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
  return described(k, "array of numbers", "each " + accepted_values(r), unit, meaning);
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
    keys.push_back(described(k, "string", "non-empty, one line", "-", "the scene's name (in the outputs)"));
  }
  {
    Key k;
    k.name = "seed";
    k.read = [](Scene& s, const toml::node& n, const Source& src) {
      s.seed = static_cast<std::uint64_t>(read_integer(n, 0, kMaxI64, src, "seed"));
    };
    k.to_toml = [](const Scene& s) { return std::to_string(s.seed); };
    k.to_json = [](const Scene& s) { return nlohmann::json(s.seed); };
    keys.push_back(described(k, "integer", ">= 0 (TOML integers are signed 64-bit)", "-",
                             "seed of the grain shapes and placement; the breakage draws use a stream derived from it"));
  }
  {
    Key k;
    k.name = "units";
    k.is_string = true;
    k.read = [](Scene&, const toml::node& n, const Source& src) {
      const auto* str = n.as_string();
      if (!str) fail_value(src, "units", n, "expected a string (\"si\")");
      if (str->get() != "si")
        fail_value(src, "units", n, "must be \"si\" (every length in m, mass in kg, time in s, force in N)");
    };
    k.to_toml = [](const Scene&) { return std::string("\"si\""); };
    k.to_json = [](const Scene&) { return nlohmann::json("si"); };
    keys.push_back(described(k, "string", "\"si\" only", "-", "the unit system: every key is in SI (m, kg, s, N, Pa)"));
  }
  // [grain]
  keys.push_back(enum_key("grain.shape", CRUSH_ACC(grain.shape),
                          std::vector<std::pair<std::string, GrainShape>>{{"random_hull", GrainShape::kRandomHull},
                                                                          {"cube", GrainShape::kCube},
                                                                          {"box", GrainShape::kBox}},
                          "random_hull: the hull of grain.vertices points area-uniform on an ellipsoid (the paper); "
                          "cube: edge 2 size_m; box: half-extents half_axes size_m (verification scenes)"));
  keys.push_back(integer_key("grain.vertices", CRUSH_ACC(grain.vertices), 4, 100000, "-",
                             "points on the ellipsoid of a random_hull grain (a solid needs four; the paper gives "
                             "none, 30 is measured: README)"));
  keys.push_back(vec3_key("grain.half_axes", CRUSH_ACC(grain.half_axes), Range::kPositive, "size_m",
                          "ellipsoid half-axes (random_hull) or box half-extents (box), as multiples of grain.size_m"));
  keys.push_back(number_key("grain.size_m", CRUSH_ACC(grain.size_m), Range::kPositive, "m",
                            "generating radius r_p of a grain (cube: half the edge)"));
  keys.push_back(number_key("grain.size_spread", CRUSH_ACC(grain.size_spread), Range::kHalfOpenUnit, "-",
                            "relative uniform spread of size_m per grain: size_m (1 +- spread); 0: all alike"));
  keys.push_back(number_key("grain.density", CRUSH_ACC(grain.density), Range::kPositive, "kg/m^3", "grain density"));
  keys.push_back(integer_key("grain.count", CRUSH_ACC(grain.count), 1, 1000000, "-", "number of grains"));
  keys.push_back(enum_key("grain.placement", CRUSH_ACC(grain.placement),
                          std::vector<std::pair<std::string, Placement>>{{"centre", Placement::kCentre},
                                                                         {"random", Placement::kRandom},
                                                                         {"stack", Placement::kStack},
                                                                         {"explicit", Placement::kExplicit}},
                          "centre: on the axis, each a small drop above the one below; random: uniform in the "
                          "cylinder, bounding spheres apart; stack: a touching column on the axis; explicit: "
                          "grain.positions"));
  {
    Key k;
    k.name = "grain.positions";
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
    keys.push_back(described(k, "array of [x, y, z]",
                             "each finite; at most grain.count entries; placement \"explicit\" needs exactly grain.count",
                             "m", "grain centres: the first grains are put there, whatever the placement"));
  }
  keys.push_back(vec3_key("grain.initial_velocity", CRUSH_ACC(grain.initial_velocity), Range::kFinite, "m/s",
                          "initial velocity of every grain"));
  keys.push_back(bool_key("grain.random_orientation", CRUSH_ACC(grain.random_orientation),
                          "random_hull grains start in a uniformly random orientation"));
  // [container]
  keys.push_back(bool_key("container.bottom_plate", CRUSH_ACC(container.bottom_plate), "a fixed bottom plate at z = 0"));
  keys.push_back(bool_key("container.cylinder", CRUSH_ACC(container.cylinder), "a cylindrical side wall about the z axis"));
  keys.push_back(number_key("container.cylinder_radius_m", CRUSH_ACC(container.cylinder_radius_m), Range::kPositive, "m",
                            "radius of the cylinder (single grain 0.125, packed bed 0.175)"));
  keys.push_back(number_key("container.friction_cylinder", CRUSH_ACC(container.friction_cylinder),
                            Range::kNonNegative, "-", "grain-cylinder Coulomb friction (the paper: 0)"));
  keys.push_back(number_key("container.friction_plate", CRUSH_ACC(container.friction_plate), Range::kFinite, "-",
                            "grain-plate Coulomb friction; < 0: solver.friction (the paper gives none)"));
  keys.push_back(vec3_key("container.gravity", CRUSH_ACC(container.gravity), Range::kFinite, "m/s^2",
                          "gravitational acceleration (zero allowed; tilted for the incline scenes)"));
  // [loading]
  keys.push_back(enum_key("loading.mode", CRUSH_ACC(loading.mode),
                          std::vector<std::pair<std::string, LoadingMode>>{{"none", LoadingMode::kNone},
                                                                           {"displacement", LoadingMode::kDisplacement},
                                                                           {"force", LoadingMode::kForce}},
                          "none: no top plate; displacement: the plate's target descends at loading.rate; force: "
                          "the load on the plate ramps at loading.rate"));
  keys.push_back(number_key("loading.rate", CRUSH_ACC(loading.rate), Range::kNonNegative, "m/s or N/s",
                            "downward speed of the target (displacement) or load rate (force; the paper: 1.2e3 N/s)"));
  keys.push_back(number_key("loading.plate_mass_kg", CRUSH_ACC(loading.plate_mass_kg), Range::kPositive, "kg",
                            "mass of the top plate: the dynamic plate of force control, the servo of displacement "
                            "control (it sets the Gauss-Seidel convergence rate, scene.h)"));
  keys.push_back(number_key("loading.machine_stiffness", CRUSH_ACC(loading.machine_stiffness), Range::kFinite, "N/m",
                            "stiffness of the loading machine between the prescribed displacement and the plate "
                            "(critically damped); <= 0: a purely kinematic plate"));
  keys.push_back(number_key("loading.h0_m", CRUSH_ACC(loading.h0_m), Range::kFinite, "m",
                            "start height of the top plate above the bottom; <= 0: loading.gap_m above the deposit"));
  keys.push_back(number_key("loading.gap_m", CRUSH_ACC(loading.gap_m), Range::kNonNegative, "m",
                            "start gap between the deposit's top and the plate (when loading.h0_m <= 0)"));
  keys.push_back(number_key("loading.force_offset_N", CRUSH_ACC(loading.force_offset_N), Range::kFinite, "N",
                            "load at the start of force control"));
  // [time]
  keys.push_back(number_key("time.dt", CRUSH_ACC(time.dt), Range::kPositive, "s", "time step (Table I)"));
  keys.push_back(number_key("time.theta", CRUSH_ACC(time.theta), Range::kTheta, "-",
                            "Moreau-Jean theta (stable in [0.5, 1]; with theta < 1 an impact penetrates by "
                            "(1 - theta) dt |u_n|)"));
  keys.push_back(number_key("time.max_time", CRUSH_ACC(time.max_time), Range::kPositiveOrInf, "s",
                            "simulated time after the deposition at which the run stops (a safety stop)"));
  keys.push_back(integer_key("time.max_steps", CRUSH_ACC(time.max_steps), kAnyInt, kMaxI64, "-",
                             "steps (deposition included) after which the run stops; < 0: no limit (the default is a safety limit)"));
  // [deposition]
  keys.push_back(bool_key("deposition.enabled", CRUSH_ACC(deposition.enabled),
                          "pour the grains under gravity until they settle, then load"));
  keys.push_back(number_key("deposition.max_time", CRUSH_ACC(deposition.max_time), Range::kNonNegative, "s",
                            "simulated time at which the pour ends at the latest"));
  keys.push_back(number_key("deposition.kinetic_energy_per_grain", CRUSH_ACC(deposition.kinetic_energy_per_grain),
                            Range::kNonNegative, "J", "the grains have settled when their mean kinetic energy is below this"));
  keys.push_back(integer_key("deposition.settle_steps", CRUSH_ACC(deposition.settle_steps), 1, INT_MAX, "-",
                             "consecutive settled steps that end the pour"));
  keys.push_back(number_key("deposition.dt", CRUSH_ACC(deposition.dt), Range::kNonNegative, "s",
                            "time step of the pour; 0: time.dt"));
  keys.push_back(number_key("deposition.gs_tolerance", CRUSH_ACC(deposition.gs_tolerance), Range::kNonNegative, "-",
                            "Gauss-Seidel tolerance of the pour; 0: solver.gs_tolerance"));
  keys.push_back(integer_key("deposition.gs_max_iterations", CRUSH_ACC(deposition.gs_max_iterations), 0, INT_MAX, "-",
                             "Gauss-Seidel sweep cap of the pour; 0: solver.gs_max_iterations"));
  keys.push_back(enum_key("deposition.method", CRUSH_ACC(deposition.method),
                          std::vector<std::pair<std::string, DepositionMethod>>{
                              {"solver", DepositionMethod::kSolver},
                              {"gauss_seidel", DepositionMethod::kGaussSeidel},
                              {"prox_newton", DepositionMethod::kProxNewton}},
                          "contact-solve method of the pour; solver: solver.method (deposition.gs_tolerance and "
                          "gs_max_iterations apply to either)"));
  // [breakage]
  keys.push_back(bool_key("breakage.enabled", CRUSH_ACC(breakage.enabled), "grains break, by breakage.rule"));
  {
    Key k;
    k.name = "breakage.rule";
    k.is_string = true;
    std::string list;
    for (const std::string& r : breakage_rule_names()) list += (list.empty() ? "" : ", ") + r;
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
    keys.push_back(described(k, "string", "one of: " + list, "-",
                             "the rule that decides whether and how a grain breaks (solver/breakage/breakage_rule.h)"));
  }
  keys.push_back(number_key("breakage.sigma_C", CRUSH_ACC(breakage.sigma_C), Range::kPositive, "Pa",
                            "compressive strength sigma_C (Table I)"));
  keys.push_back(number_key("breakage.sigma_T", CRUSH_ACC(breakage.sigma_T), Range::kPositive, "Pa",
                            "tensile strength sigma_T (Table I)"));
  keys.push_back(number_key("breakage.sigma_S", CRUSH_ACC(breakage.sigma_S), Range::kPositive, "Pa",
                            "shear strength sigma_S (the paper's shear line read as sigma_S = sigma_T)"));
  keys.push_back(number_key("breakage.d0", CRUSH_ACC(breakage.d0), Range::kPositive, "m",
                            "Weibull reference diameter d0, Eq. (4)"));
  keys.push_back(number_key("breakage.weibull_m", CRUSH_ACC(breakage.weibull_m), Range::kPositive, "-",
                            "Weibull modulus m, Eq. (4)"));
  keys.push_back(number_key("breakage.pf", CRUSH_ACC(breakage.pf), Range::kOpenUnit, "-",
                            "failure probability P_f at which Eq. (3) is inverted for a grain's strength"));
  keys.push_back(number_key("breakage.beta", CRUSH_ACC(breakage.beta), Range::kNonNegative, "-",
                            "split-plane exponent: n_p = lambda^beta n_sigma + (1 - lambda^beta) n_long"));
  keys.push_back(enum_key("breakage.diameter", CRUSH_ACC(breakage.diameter),
                          std::vector<std::pair<std::string, DiameterMeasure>>{
                              {"circumscribed", DiameterMeasure::kCircumscribed}, {"centroid", DiameterMeasure::kCentroid}},
                          "d of the Weibull scaling: circumscribed (smallest enclosing sphere, the paper) or "
                          "centroid (2 max |v - centroid|, kept to measure the choice)"));
  keys.push_back(enum_key("breakage.lever", CRUSH_ACC(breakage.lever),
                          std::vector<std::pair<std::string, StressLever>>{{"contact", StressLever::kContact},
                                                                           {"branch", StressLever::kBranch}},
                          "lever arm of a contact in the grain stress Eq. (2): contact (x_contact - x_centre) or "
                          "branch (centre to centre, the mirror image at a plate)"));
  keys.push_back(number_key("breakage.min_volume_m3", CRUSH_ACC(breakage.min_volume_m3), Range::kNonNegative, "m^3",
                            "a split that would leave a part smaller than this is refused (and named)"));
  keys.push_back(integer_key("breakage.max_generation", CRUSH_ACC(breakage.max_generation), INT_MIN, INT_MAX, "-",
                             "grains with more fractures than this are removed (packed bed: 10); < 0: no cap"));
  keys.push_back(integer_key("breakage.max_fragments", CRUSH_ACC(breakage.max_fragments), 1, INT_MAX, "-",
                             "runaway guard: a split that would make more grains than this stops the run "
                             "(status fragment_limit, naming the rule and the grain; exit 1, complete false)"));
  keys.push_back(bool_key("breakage.rigid_velocity_inheritance", CRUSH_ACC(breakage.rigid_velocity_inheritance),
                          "the parts of a split move with the parent's rigid motion; false: both keep its v and "
                          "omega (the paper)"));
  {
    Key k;
    k.name = "breakage.params";
    k.read = [](Scene& s, const toml::node& n, const Source& src) {
      const auto* t = n.as_table();
      if (!t) fail_value(src, "breakage.params", n, "expected a table of numbers (the rule's own parameters)");
      for (auto&& [name, value] : *t) read_rule_parameter(s, std::string(name.str()), value, src);
    };
    k.to_toml = [](const Scene& s) {
      std::string t = "{";
      for (const auto& [name, value] : s.breakage.params)
        t += std::string(t.size() > 1 ? ", " : "") + toml_key(name) + " = " + toml_double(value);
      return t + "}";
    };
    k.to_json = [](const Scene& s) {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& [name, value] : s.breakage.params) j[name] = json_double(value);
      return j;
    };
    k.omit = [](const Scene& s) { return s.breakage.params.empty(); };
    keys.push_back(described(k, "table of numbers", "the parameters the rule declares, each in its range (below)",
                             "per parameter",
                             "the rule's own parameters, e.g. [breakage.params] or --set breakage.params.NAME=VALUE; "
                             "those not set take the rule's defaults"));
  }
  // [stop]
  keys.push_back(number_key("stop.h_m", CRUSH_ACC(stop.h_m), Range::kFinite, "m",
                            "stop when the plate height falls to this (single grain); <= 0: off"));
  keys.push_back(number_key("stop.force_N", CRUSH_ACC(stop.force_N), Range::kFinite, "N",
                            "stop when the plate load reaches this (packed bed): the applied load under force "
                            "control, the measured plate force under displacement control; <= 0: off"));
  keys.push_back(bool_key("stop.first_break", CRUSH_ACC(stop.first_break), "stop at the first fracture"));
  keys.push_back(number_key("stop.kinetic_energy_J", CRUSH_ACC(stop.kinetic_energy_J), Range::kFinite, "J",
                            "stop when the total kinetic energy falls below this, after stop.min_time; <= 0: off"));
  keys.push_back(number_key("stop.min_time", CRUSH_ACC(stop.min_time), Range::kNonNegative, "s",
                            "time after the start of loading before stop.kinetic_energy_J is checked"));
  // [output]
  keys.push_back(integer_key("output.timeseries_every", CRUSH_ACC(output.timeseries_every), 1, INT_MAX, "steps",
                             "steps between rows of timeseries.csv, counted in the pour from the start and in the "
                             "loading from its start (solver/scene/run_loop.h)"));
  keys.push_back(number_list_key("output.snapshot_h_m", CRUSH_ACC(output.snapshot_h_m), Range::kPositive, "m",
                                 "plate heights at which fragments_/contacts_ snapshots are taken"));
  keys.push_back(number_list_key("output.snapshot_force_N", CRUSH_ACC(output.snapshot_force_N), Range::kPositive, "N",
                                 "plate loads at which fragments_/contacts_ snapshots are taken (the load stop.force_N "
                                 "reads)"));
  keys.push_back(integer_key("output.vtk_every", CRUSH_ACC(output.vtk_every), 0, INT_MAX, "steps",
                             "steps between ParaView frames; 0: off"));
  keys.push_back(integer_key("output.checkpoint_every", CRUSH_ACC(output.checkpoint_every), 0, INT_MAX, "steps",
                             "steps between checkpoints; 0: off"));
  keys.push_back(bool_key("output.export_fclib", CRUSH_ACC(output.export_fclib),
                          "write the friction-contact problems of output.export_fclib_steps to DIR/fclib/"));
  {
    Key k;
    k.name = "output.export_fclib_steps";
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
    keys.push_back(described(k, "array of integers", "each >= 0", "-",
                             "steps whose friction-contact problem is exported; empty: the last step"));
  }
  // [solver]
  keys.push_back(number_key("solver.friction", CRUSH_ACC(solver.friction), Range::kNonNegative, "-",
                            "grain-grain Coulomb friction mu (single grain 0.3, packed bed 0.4)"));
  keys.push_back(enum_key("solver.method", CRUSH_ACC(solver.method),
                          std::vector<std::pair<std::string, FrictionMethod>>{
                              {"gauss_seidel", FrictionMethod::kGaussSeidel}, {"prox_newton", FrictionMethod::kProxNewton}},
                          "the contact solve: gauss_seidel (nonlinear Gauss-Seidel, exact local solves), prox_newton "
                          "(Gauss-Seidel warm-up, then proximal Newton steps: solver/dynamics/prox_newton.h)"));
  keys.push_back(number_key("solver.gs_tolerance", CRUSH_ACC(solver.gs_tolerance), Range::kPositive, "-",
                            "the contact solve stops when Siconos' error measure fc3d_error (relative) is below this"));
  keys.push_back(integer_key("solver.gs_max_iterations", CRUSH_ACC(solver.gs_max_iterations), 1, INT_MAX, "-",
                             "Gauss-Seidel sweeps per step at most (steps that reach it are counted, not hidden)"));
  keys.push_back(enum_key("solver.gs_order", CRUSH_ACC(solver.gs_order),
                          std::vector<std::pair<std::string, SweepOrder>>{{"forward", SweepOrder::kForward},
                                                                          {"symmetric", SweepOrder::kSymmetric},
                                                                          {"coloured", SweepOrder::kColoured}},
                          "Gauss-Seidel sweep order: forward (as Siconos NSGS), symmetric (forward and backward "
                          "alternate) or coloured (by colours of contacts on disjoint bodies, each colour on "
                          "solver.threads threads, the plates' contacts serially; direction alternates)"));
  keys.push_back(number_key("solver.newton_warmup_tolerance", CRUSH_ACC(solver.newton_warmup_tolerance),
                            Range::kPositive, "-",
                            "prox_newton: the Gauss-Seidel warm-up stops at this error (or newton_warmup_sweeps)"));
  keys.push_back(integer_key("solver.newton_warmup_sweeps", CRUSH_ACC(solver.newton_warmup_sweeps), 0, INT_MAX, "-",
                             "prox_newton: Gauss-Seidel warm-up sweeps per step at most"));
  keys.push_back(integer_key("solver.newton_max_iterations", CRUSH_ACC(solver.newton_max_iterations), 1, INT_MAX, "-",
                             "prox_newton: Newton iterations (sparse factorisations) per step at most (steps that "
                             "reach it are counted, not hidden)"));
  keys.push_back(enum_key("solver.newton_inner", CRUSH_ACC(solver.newton_inner),
                          std::vector<std::pair<std::string, BodyInnerSolver>>{
                              {"hybrid", BodyInnerSolver::kHybrid},
                              {"alart_curnier", BodyInnerSolver::kAlartCurnier},
                              {"augmented_lagrangian", BodyInnerSolver::kPrimalAugmentedLagrangian}},
                          "prox_newton: the inner solve of its proximal steps (hybrid: Alart-Curnier, and the "
                          "augmented Lagrangian after four stalls)"));
  keys.push_back(integer_key("solver.newton_anderson_memory", CRUSH_ACC(solver.newton_anderson_memory), 0, 100, "-",
                             "prox_newton: Anderson acceleration of the augmented Lagrangian steps over this many "
                             "past steps (an extrapolation is kept only when it lowers the error); 0: off"));
  keys.push_back(number_key("solver.contact_margin", CRUSH_ACC(solver.contact_margin), Range::kNonNegative,
                            "fraction of d",
                            "a contact point enters the problem when its gap is below this fraction of the smaller "
                            "grain's diameter"));
  keys.push_back(bool_key("solver.brute_force_pairs", CRUSH_ACC(solver.brute_force_pairs),
                          "test all pairs instead of the broad phase (a handful of grains)"));
  keys.push_back(bool_key("solver.warm_start", CRUSH_ACC(solver.warm_start),
                          "start from the last step's impulses and common planes of persistent contacts"));
  // At most 1024: libgomp crashed in GOMP_parallel at 100000 (issue 16), and 1000 already ran 200x slower.
  keys.push_back(integer_key("solver.threads", CRUSH_ACC(solver.threads), 1, 1024, "-",
                             "OpenMP threads of the contact detection and of coloured Gauss-Seidel sweeps (results identical)"));
  keys.push_back(number_key("solver.overlap_recovery", CRUSH_ACC(solver.overlap_recovery), Range::kUnitInterval, "-",
                            "fraction of an existing overlap removed per step; 0: held, not pushed out"));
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
    // Only files inside the including scene's folder tree (links resolved): no absolute paths, no '..'
    // out of it, so that a scene cannot read /etc/passwd or another user's files.
    const fs::path root_dir = fs::canonical(fs::path(base_dir), ec);
    const fs::path target = ec ? fs::path() : fs::canonical(inc_path, ec);
    const fs::path rel = ec ? fs::path() : target.lexically_relative(root_dir);
    if (ec || rel.empty() || *rel.begin() == "..")
      fail_value(src, "include", *inc,
                 "outside the scene's folder '" + base_dir + "' (an include names a file in that folder or below it)");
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
  // Control characters (a newline in the value) shown escaped, so that the message stays one line.
  std::string shown;
  for (unsigned char ch : assignment) {
    if (ch < 0x20 || ch == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      shown += buf;
    } else {
      shown += static_cast<char>(ch);
    }
  }
  const Source src{"--set '" + shown + "'"};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail(src, "expected key=value (e.g. --set time.dt=1e-4)");
  std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  while (!key.empty() && key.back() == ' ') key.pop_back();
  while (!key.empty() && key.front() == ' ') key.erase(key.begin());
  if (key == "include") fail(src, "include is only allowed in a scene file");
  if (key.rfind(kRuleParamsPrefix, 0) == 0 && key.size() > std::strlen(kRuleParamsPrefix)) {
    toml::table doc;
    try {
      doc = toml::parse("v = " + value + "\n");
    } catch (const toml::parse_error&) {
      fail(src, "key '" + key + "' = " + value + ": expected a number");
    }
    read_rule_parameter(scene, key.substr(std::strlen(kRuleParamsPrefix)), *doc.get("v"), src);
    return;
  }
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
  // The rule's own parameters against its declaration (the rule is only known once every key is read).
  // (`declared` must name the rule's own list: a conditional `declared ? *declared : std::vector{}` would copy
  // it into a temporary that dies with the loop, and `p` would point into freed memory.)
  static const std::vector<RuleParameter> kNoParameters;
  const std::vector<RuleParameter>* found = breakage_rule_parameters(s.breakage.rule);
  const std::vector<RuleParameter>& declared = found ? *found : kNoParameters;
  for (const auto& [name, value] : s.breakage.params) {
    const std::string key = kRuleParamsPrefix + name;
    const std::string shown = "key '" + key + "' = " + toml_double(value);
    const RuleParameter* p = nullptr;
    std::string names;
    for (const RuleParameter& d : declared) {
      names += (names.empty() ? "" : ", ") + std::string(d.name);
      if (name == d.name) p = &d;
    }
    if (!p)
      fail(src, shown + ": rule \"" + s.breakage.rule + "\" declares no parameter '" + name + "' (its parameters: " +
                    (names.empty() ? "none" : names) + ")");
    const std::string why = check_rule_parameter(*p, value);
    if (!why.empty()) fail(src, shown + ": " + why);
  }
  // Then the rule's condition across them (random_pf: pf_min below pf_max), defaults included.
  const std::string why = check_rule_parameters_together(s.breakage.rule, s.breakage.params);
  if (!why.empty()) {
    std::string table;
    for (const auto& [name, value] : s.breakage.params)
      table += (table.empty() ? "" : ", ") + toml_key(name) + " = " + toml_double(value);
    fail(src, "key 'breakage.params' = {" + table + "}: " + why + " (rule \"" + s.breakage.rule + "\")");
  }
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
    if (k.omit && k.omit(scene)) continue;
    out += leaf_of(k.name) + " = " + k.to_toml(scene) + "\n";
  }
  return out;
}

nlohmann::json scene_to_json(const Scene& scene) {
  nlohmann::json j = nlohmann::json::object();
  for (const Key& k : all_keys()) {
    if (k.omit && k.omit(scene)) continue;
    const auto dot = k.name.find('.');
    if (dot == std::string::npos) j[k.name] = k.to_json(scene);
    else j[k.name.substr(0, dot)][k.name.substr(dot + 1)] = k.to_json(scene);
  }
  return j;
}

std::vector<SceneKeyDoc> scene_keys() {
  const Scene defaults;
  std::vector<SceneKeyDoc> out;
  for (const Key& k : all_keys()) out.push_back({k.name, k.type, k.to_toml(defaults), k.accepted, k.unit, k.meaning});
  return out;
}

std::string scene_keys_markdown() {
  // A table cell: '|' would end it.
  const auto cell = [](const std::string& text) {
    std::string out;
    for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  std::string md =
      "# Scene keys\n\n"
      "Every key of a scene file, generated by `crushbench keys` from the key table of `app/io/scene_file.cpp` "
      "(the defaults are those of `solver/scene/scene.h`); a unit test keeps this file equal to that output. "
      "A scene file (TOML) says only what differs from the defaults; a top-level `include = \"base.toml\"` "
      "(relative to the including file, one level deep) starts from another scene, and `--set key=value` "
      "overrides a key with a TOML literal. A value outside its accepted range is refused with one line naming "
      "the key and the value (exit code 2).\n";
  std::string section = "-";
  for (const SceneKeyDoc& k : scene_keys()) {
    const auto dot = k.key.find('.');
    const std::string sec = dot == std::string::npos ? "" : k.key.substr(0, dot);
    if (sec != section) {
      md += "\n## " + (sec.empty() ? std::string("Top level") : "[" + sec + "]") + "\n\n";
      md += "| key | type | default | accepted | unit | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
      section = sec;
    }
    md += "| `" + k.key + "` | " + cell(k.type) + " | `" + cell(k.default_value) + "` | " + cell(k.accepted) + " | " +
          cell(k.unit) + " | " + cell(k.meaning) + " |\n";
  }
  // The rules' own parameters, from their declarations (solver/breakage/rule_<name>.cpp).
  md += "\n## Rule parameters ([breakage.params])\n\nEach rule declares its own parameters in its own file; "
        "[breakage.params] may set only those of the scene's breakage.rule.\n\n";
  md += "| rule | parameter | default | accepted | unit | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const std::string& rule : breakage_rule_names()) {
    const std::vector<RuleParameter>& declared = *breakage_rule_parameters(rule);
    if (declared.empty()) md += "| `" + rule + "` | (none) | | | | |\n";
    for (const RuleParameter& p : declared)
      md += "| `" + rule + "` | `" + p.name + "` | `" + toml_double(p.default_value) + "` | " +
            cell(rule_parameter_range(p)) + " | " + cell(p.unit) + " | " + cell(p.meaning) + " |\n";
  }
  return md;
}

}  // namespace crush::io
