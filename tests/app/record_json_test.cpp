// RunRecord <-> JSON: bit-exact round trips (special doubles, random bit patterns, a synthetic record
// with every field set, a record of a real run), and every failure status on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "app/io/record_json.h"
#include "app/io/scene_file.h"
#include "solver/common/rng.h"
#include "validation/ensemble.h"

namespace {

using crush::io::exact_double_from_json;
using crush::io::exact_double_to_json;
using crush::io::record_from_json;
using crush::io::record_from_json_text;
using crush::io::record_to_json;
using crush::io::RecordJsonStatus;
using crush::validation::RunRecord;
using nlohmann::json;

std::uint64_t bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
double from_bits(std::uint64_t b) {
  double v = 0.0;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// Through text, as the ranks and ensemble.json carry it.
double round_trip(double v) {
  const std::string text = json::array({exact_double_to_json(v)}).dump();
  const json back = json::parse(text);
  double out = 12345.0;
  EXPECT_EQ(exact_double_from_json(back[0], out), RecordJsonStatus::kOk) << text;
  return out;
}

TEST(RecordJson, SpecialDoublesKeepTheirBits) {
  using L = std::numeric_limits<double>;
  const double values[] = {0.0,
                           -0.0,
                           1.0,
                           0.1,
                           1.0 / 3.0,
                           -2.5e-300,
                           L::min(),
                           L::denorm_min(),
                           -L::denorm_min(),
                           L::max(),
                           L::lowest(),
                           L::epsilon(),
                           std::nextafter(1.0, 2.0),
                           std::nextafter(0.1, 0.0),
                           9007199254740993.0,  // 2^53 + 1 rounds to 2^53: a plain double either way
                           L::infinity(),
                           -L::infinity(),
                           L::quiet_NaN(),
                           -L::quiet_NaN(),                  // x86's default NaN (0.0 / 0.0) has the sign bit set
                           from_bits(0x7ff0000000000001ULL),  // signalling NaN with payload 1
                           from_bits(0xfff8dead0000beefULL)};
  for (double v : values) EXPECT_EQ(bits(round_trip(v)), bits(v)) << v;
}

TEST(RecordJson, RandomBitPatternsKeepTheirBits) {
  // 1e5 patterns over the whole 64-bit space: every exponent (denormals, NaNs, infinities) is hit.
  crush::Rng rng(20260101);
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t b = rng.next_u64();
    ASSERT_EQ(bits(round_trip(from_bits(b))), b) << std::hex << b;
  }
}

TEST(RecordJson, NonFiniteSpelling) {
  EXPECT_EQ(exact_double_to_json(std::numeric_limits<double>::infinity()), json("inf"));
  EXPECT_EQ(exact_double_to_json(-std::numeric_limits<double>::infinity()), json("-inf"));
  EXPECT_EQ(exact_double_to_json(from_bits(0x7ff8000000000000ULL)), json("nan:7ff8000000000000"));
  EXPECT_TRUE(exact_double_to_json(2.5).is_number_float());
  double v = 0.0;
  EXPECT_EQ(exact_double_from_json(json(3), v), RecordJsonStatus::kOk);  // integers are accepted
  EXPECT_EQ(v, 3.0);
}

TEST(RecordJson, BadDoubles) {
  double v = 0.0;
  EXPECT_EQ(exact_double_from_json(json(true), v), RecordJsonStatus::kWrongType);
  EXPECT_EQ(exact_double_from_json(json(nullptr), v), RecordJsonStatus::kWrongType);
  EXPECT_EQ(exact_double_from_json(json("NaN"), v), RecordJsonStatus::kBadValue);
  EXPECT_EQ(exact_double_from_json(json("nan:7ff8"), v), RecordJsonStatus::kBadValue);             // too short
  EXPECT_EQ(exact_double_from_json(json("nan:7ff800000000000g"), v), RecordJsonStatus::kBadValue);  // not hex
  EXPECT_EQ(exact_double_from_json(json("nan:3ff0000000000000"), v), RecordJsonStatus::kBadValue);  // 1.0, not NaN
  EXPECT_EQ(exact_double_from_json(json("1.5"), v), RecordJsonStatus::kBadValue);
}

// Every field of a record, compared by bits.
void expect_same(const RunRecord& a, const RunRecord& b) {
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.ok, b.ok);
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(bits(a.initial_diameter_m), bits(b.initial_diameter_m));
  EXPECT_EQ(bits(a.initial_volume_m3), bits(b.initial_volume_m3));
  EXPECT_EQ(bits(a.plate_start_height_m), bits(b.plate_start_height_m));
  ASSERT_EQ(a.first_break.has_value(), b.first_break.has_value());
  if (a.first_break) {
    const auto &x = *a.first_break, &y = *b.first_break;
    EXPECT_EQ(bits(x.time_s), bits(y.time_s));
    EXPECT_EQ(x.step, y.step);
    EXPECT_EQ(x.parent_id, y.parent_id);
    EXPECT_EQ(x.generation, y.generation);
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(bits(x.sigma_eff_Pa), bits(y.sigma_eff_Pa));
    EXPECT_EQ(bits(x.sigma_critical_Pa), bits(y.sigma_critical_Pa));
    EXPECT_EQ(bits(x.sigma_zz_Pa), bits(y.sigma_zz_Pa));
    EXPECT_EQ(bits(x.diameter_m), bits(y.diameter_m));
    EXPECT_EQ(bits(x.top_force_N), bits(y.top_force_N));
    EXPECT_EQ(bits(x.cut_area_m2), bits(y.cut_area_m2));
    EXPECT_EQ(x.split_done, y.split_done);
    EXPECT_EQ(x.split_status, y.split_status);
  }
  ASSERT_EQ(a.series.size(), b.series.size());
  for (std::size_t i = 0; i < a.series.size(); ++i) {
    const auto &x = a.series[i], &y = b.series[i];
    EXPECT_EQ(bits(x.t_s), bits(y.t_s));
    EXPECT_EQ(bits(x.u_z_m), bits(y.u_z_m));
    EXPECT_EQ(bits(x.h_m), bits(y.h_m));
    EXPECT_EQ(bits(x.top_force_N), bits(y.top_force_N));
    EXPECT_EQ(bits(x.load_N), bits(y.load_N));
    EXPECT_EQ(bits(x.fracture_area_m2), bits(y.fracture_area_m2));
    EXPECT_EQ(bits(x.kinetic_energy_J), bits(y.kinetic_energy_J));
    EXPECT_EQ(x.grains, y.grains);
    EXPECT_EQ(x.contacts, y.contacts);
    EXPECT_EQ(x.gs_iterations, y.gs_iterations);
  }
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  for (std::size_t s = 0; s < a.snapshots.size(); ++s) {
    const auto &x = a.snapshots[s], &y = b.snapshots[s];
    EXPECT_EQ(x.tag, y.tag);
    EXPECT_EQ(bits(x.h_m), bits(y.h_m));
    EXPECT_EQ(bits(x.load_N), bits(y.load_N));
    EXPECT_EQ(bits(x.u_z_m), bits(y.u_z_m));
    EXPECT_EQ(bits(x.t_s), bits(y.t_s));
    ASSERT_EQ(x.fragments.size(), y.fragments.size());
    for (std::size_t i = 0; i < x.fragments.size(); ++i) {
      const auto &f = x.fragments[i], &g = y.fragments[i];
      EXPECT_EQ(f.id, g.id);
      EXPECT_EQ(f.generation, g.generation);
      EXPECT_EQ(bits(f.volume_m3), bits(g.volume_m3));
      EXPECT_EQ(bits(f.diameter_m), bits(g.diameter_m));
      EXPECT_EQ(bits(f.eq_diameter_m), bits(g.eq_diameter_m));
      EXPECT_EQ(f.coordination, g.coordination);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(f.position[k]), bits(g.position[k]));
    }
    ASSERT_EQ(x.contacts.size(), y.contacts.size());
    for (std::size_t i = 0; i < x.contacts.size(); ++i) {
      const auto &c = x.contacts[i], &d = y.contacts[i];
      EXPECT_EQ(c.id_a, d.id_a);
      EXPECT_EQ(c.id_b, d.id_b);
      EXPECT_EQ(bits(c.normal_force_N), bits(d.normal_force_N));
      EXPECT_EQ(c.generation_a, d.generation_a);
      EXPECT_EQ(c.generation_b, d.generation_b);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(bits(c.normal[k]), bits(d.normal[k]));
        EXPECT_EQ(bits(c.point[k]), bits(d.point[k]));
      }
    }
  }
  EXPECT_EQ(bits(a.wall_time_s), bits(b.wall_time_s));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.unconverged_steps, b.unconverged_steps);
  EXPECT_EQ(a.capped_steps, b.capped_steps);
  EXPECT_EQ(a.stalled_steps, b.stalled_steps);
  EXPECT_EQ(a.failed_steps, b.failed_steps);
  EXPECT_EQ(bits(a.mean_newton_iterations), bits(b.mean_newton_iterations));
  EXPECT_EQ(bits(a.max_residual), bits(b.max_residual));
  EXPECT_EQ(bits(a.mean_gs_iterations), bits(b.mean_gs_iterations));
  EXPECT_EQ(a.breaks, b.breaks);
  EXPECT_EQ(bits(a.fracture_area_m2), bits(b.fracture_area_m2));
  EXPECT_EQ(a.final_grains, b.final_grains);
  EXPECT_EQ(bits(a.final_u_z_m), bits(b.final_u_z_m));
}

// A record whose doubles are random bit patterns (NaNs and infinities included) and whose integers
// reach their types' limits.
RunRecord synthetic_record(std::uint64_t seed) {
  crush::Rng rng(seed);
  auto d = [&rng] { return from_bits(rng.next_u64()); };
  RunRecord r;
  r.seed = std::numeric_limits<std::uint64_t>::max() - seed;
  r.status = "max_steps";
  r.ok = true;
  r.error = "quote \" backslash \\ newline \n tab \t unicode \xc3\xa9";
  r.initial_diameter_m = d();
  r.initial_volume_m3 = d();
  r.plate_start_height_m = std::numeric_limits<double>::quiet_NaN();
  crush::BreakEvent e;
  e.time_s = d();
  e.step = std::numeric_limits<std::int64_t>::max();
  e.parent_id = std::numeric_limits<std::int64_t>::min();
  e.generation = 3;
  e.mode = crush::FailureMode::kShear;
  e.sigma_eff_Pa = d();
  e.sigma_critical_Pa = d();
  e.sigma_zz_Pa = -0.0;
  e.diameter_m = d();
  e.top_force_N = d();
  e.cut_area_m2 = d();
  e.split_done = false;
  e.split_status = crush::SplitStatus::kDegenerateHull;
  r.first_break = e;
  for (int i = 0; i < 7; ++i) {
    crush::validation::TimeRow t;
    t.t_s = d(), t.u_z_m = d(), t.h_m = d(), t.top_force_N = d(), t.load_N = d(), t.fracture_area_m2 = d();
    t.kinetic_energy_J = d();
    t.grains = std::numeric_limits<int>::max() - i;
    t.contacts = std::numeric_limits<int>::min() + i;
    t.gs_iterations = i;
    r.series.push_back(t);
  }
  for (int s = 0; s < 3; ++s) {
    crush::validation::Snapshot snap;
    snap.tag = s == 2 ? "final" : crush::height_tag(0.01 * (s + 1));
    snap.h_m = d(), snap.load_N = d(), snap.u_z_m = d(), snap.t_s = d();
    for (int i = 0; i < 5 * s; ++i) {  // snapshot 0 has empty tables
      crush::FragmentRecord f;
      f.id = static_cast<std::int64_t>(rng.next_u64());
      f.generation = i;
      f.volume_m3 = d(), f.diameter_m = d(), f.eq_diameter_m = d();
      f.coordination = -i;
      f.position = crush::Vec3(d(), d(), d());
      snap.fragments.push_back(f);
      crush::ContactPairRecord c;
      c.id_a = -1 - i;
      c.id_b = static_cast<std::int64_t>(rng.next_u64());
      c.normal = crush::Vec3(d(), d(), d());
      c.normal_force_N = d();
      c.generation_a = -1;
      c.generation_b = i;
      c.point = crush::Vec3(d(), d(), d());
      snap.contacts.push_back(c);
    }
    r.snapshots.push_back(snap);
  }
  r.wall_time_s = d();
  r.steps = 123456789012345;
  r.unconverged_steps = 7;
  r.capped_steps = 5;
  r.stalled_steps = 1;
  r.failed_steps = 1;
  r.mean_gs_iterations = d();
  r.mean_newton_iterations = d();
  r.max_residual = d();
  r.breaks = 42;
  r.fracture_area_m2 = d();
  r.final_grains = 11;
  r.final_u_z_m = d();
  return r;
}

RunRecord through_text(const RunRecord& r) {
  RunRecord back;
  std::string why;
  const RecordJsonStatus s = record_from_json_text(record_to_json(r).dump(), back, why);
  EXPECT_EQ(s, RecordJsonStatus::kOk) << why;
  return back;
}

TEST(RecordJson, SyntheticRecordRoundTripsBitForBit) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const RunRecord r = synthetic_record(seed);
    expect_same(r, through_text(r));
  }
}

TEST(RecordJson, RecordWithoutBreakOrRows) {
  RunRecord r;
  r.status = "build_failed";
  r.error = "grain.count: 0";
  const RunRecord back = through_text(r);
  expect_same(r, back);
  EXPECT_FALSE(back.first_break.has_value());
  EXPECT_TRUE(record_to_json(r)["first_break"].is_null());
}

TEST(RecordJson, SameRecordSameText) {
  const RunRecord r = synthetic_record(9);
  EXPECT_EQ(record_to_json(r).dump(), record_to_json(synthetic_record(9)).dump());
  // write -> read -> write gives the same text
  EXPECT_EQ(record_to_json(through_text(r)).dump(), record_to_json(r).dump());
}

TEST(RecordJson, RealRunRoundTripsBitForBit) {
  // A 2.5 cm cube settling on the plate for 200 steps: a real record with series rows and a snapshot.
  const crush::Scene scene = crush::io::resolve_scene(std::string(CRUSHBENCH_SOURCE_DIR) + "/data/scenes/verify/rest.toml",
                                                      {"time.max_steps=200"}, nullptr);
  crush::validation::RecordOptions opt;
  opt.series_every = 20;
  const RunRecord r = crush::validation::run_realisation(scene, opt);
  ASSERT_TRUE(r.ok) << r.status << " " << r.error;
  ASSERT_FALSE(r.series.empty());
  ASSERT_FALSE(r.snapshots.empty());
  ASSERT_FALSE(r.snapshots.back().fragments.empty());
  expect_same(r, through_text(r));
}

// ---------------------------------------------------------------- bad input
RecordJsonStatus read(const json& j, std::string& why) {
  RunRecord out;
  return record_from_json(j, out, why);
}

TEST(RecordJson, NotJson) {
  RunRecord out;
  std::string why;
  EXPECT_EQ(record_from_json_text("{\"seed\": ", out, why), RecordJsonStatus::kParseError);
  EXPECT_FALSE(why.empty());
  EXPECT_EQ(record_from_json_text("[1, 2]", out, why), RecordJsonStatus::kWrongType);
}

TEST(RecordJson, MissingKeyNamesItsPath) {
  json j = record_to_json(synthetic_record(4));
  j.erase("final_u_z_m");
  std::string why;
  EXPECT_EQ(read(j, why), RecordJsonStatus::kMissingKey);
  EXPECT_NE(why.find("final_u_z_m"), std::string::npos) << why;

  j = record_to_json(synthetic_record(4));
  j["snapshots"][1]["fragments"].erase("z_m");
  EXPECT_EQ(read(j, why), RecordJsonStatus::kMissingKey);
  EXPECT_NE(why.find("snapshots[1].fragments.z_m"), std::string::npos) << why;
}

TEST(RecordJson, WrongTypes) {
  std::string why;
  json j = record_to_json(synthetic_record(5));
  j["ok"] = 1;
  EXPECT_EQ(read(j, why), RecordJsonStatus::kWrongType);
  j = record_to_json(synthetic_record(5));
  j["seed"] = -1;
  EXPECT_EQ(read(j, why), RecordJsonStatus::kWrongType);
  j = record_to_json(synthetic_record(5));
  j["series"]["grains"][0] = std::int64_t{1} << 40;  // beyond int
  EXPECT_EQ(read(j, why), RecordJsonStatus::kWrongType);
  EXPECT_NE(why.find("series.grains[0]"), std::string::npos) << why;
  j = record_to_json(synthetic_record(5));
  j["series"]["t_s"][2] = true;
  EXPECT_EQ(read(j, why), RecordJsonStatus::kWrongType);
  j = record_to_json(synthetic_record(5));
  j["snapshots"] = json::object();
  EXPECT_EQ(read(j, why), RecordJsonStatus::kWrongType);
}

TEST(RecordJson, BadValues) {
  std::string why;
  json j = record_to_json(synthetic_record(6));
  j["first_break"]["mode"] = "sideways";
  EXPECT_EQ(read(j, why), RecordJsonStatus::kBadValue);
  EXPECT_NE(why.find("first_break.mode"), std::string::npos) << why;
  j = record_to_json(synthetic_record(6));
  j["initial_volume_m3"] = "nan:zzzzzzzzzzzzzzzz";
  EXPECT_EQ(read(j, why), RecordJsonStatus::kBadValue);
}

TEST(RecordJson, ColumnsOfUnequalLength) {
  std::string why;
  json j = record_to_json(synthetic_record(7));
  j["snapshots"][2]["contacts"]["id_b"].push_back(1);
  EXPECT_EQ(read(j, why), RecordJsonStatus::kColumnLength);
  EXPECT_NE(why.find("snapshots[2].contacts.id_b"), std::string::npos) << why;
}

TEST(RecordJson, StatusNames) {
  EXPECT_STREQ(to_string(RecordJsonStatus::kOk), "ok");
  EXPECT_STREQ(to_string(RecordJsonStatus::kColumnLength), "column_length");
}

}  // namespace
