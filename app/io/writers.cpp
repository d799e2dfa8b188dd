#include "app/io/writers.h"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "solver/geometry/enclosing_sphere.h"
#include "solver/scene/observers.h"

namespace crush::io {

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

namespace {

nlohmann::json jd(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json jv(const Vec3& v) { return {jd(v.x()), jd(v.y()), jd(v.z())}; }

std::int64_t successful_breaks(const Simulation& sim) {
  std::int64_t n = 0;
  for (const BreakEvent& e : sim.breaks()) n += e.split_done ? 1 : 0;
  return n;
}

}  // namespace

// ---------------------------------------------------------------- timeseries

const char* timeseries_header() {
  return "step,t_s,phase,u_z_m,h_m,top_force_N,applied_load_N,fracture_area_m2,kinetic_energy_J,grains,contacts,"
         "active_contacts,gs_iterations,breaks";
}

TimeseriesRow make_timeseries_row(const Simulation& sim, const SimulationStepInfo& info) {
  TimeseriesRow r;
  const World& w = sim.world();
  r.step = w.step_count();
  r.t_s = w.time();
  r.phase = sim.run_phase();
  r.u_z_m = sim.plate_displacement();
  r.h_m = sim.plate_height();
  r.top_force_N = sim.top_force();
  r.applied_load_N = sim.applied_load();
  r.fracture_area_m2 = sim.fracture_area();
  r.kinetic_energy_J = w.kinetic_energy();
  r.grains = static_cast<std::int64_t>(w.bodies().size());
  r.contacts = info.stats.contacts;
  r.active_contacts = info.stats.active_contacts;
  r.gs_iterations = info.stats.iterations;
  r.breaks = successful_breaks(sim);
  return r;
}

TimeseriesWriter::~TimeseriesWriter() {
  if (f_) std::fclose(f_);
}

// The file starts as `text` written through a temporary file and a rename (which replaces a link at
// `path`, never its target) and is then opened for appending without following links.
IoStatus TimeseriesWriter::start(const std::string& path, const std::string& text) {
  if (f_) std::fclose(f_);
  f_ = nullptr;
  const IoStatus s = write_file_atomic(path, text, Durability::kNoFsync);
  if (s != IoStatus::kOk) return s;
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return IoStatus::kOpenFailed;
  f_ = ::fdopen(fd, "a");
  if (!f_) {
    ::close(fd);
    return IoStatus::kOpenFailed;
  }
  return IoStatus::kOk;
}

IoStatus TimeseriesWriter::create(const std::string& path) {
  rows_ = 0;
  return start(path, std::string(timeseries_header()) + "\n");
}

IoStatus TimeseriesWriter::resume(const std::string& path, std::int64_t keep_rows) {
  std::string text;
  if (read_whole_file(path, text) != IoStatus::kOk) {
    // The file is gone: start it again (the rows before the checkpoint are lost, the rest is right).
    const IoStatus s = create(path);
    return s;
  }
  std::size_t pos = text.find('\n');
  std::int64_t rows = 0;
  while (pos != std::string::npos && rows < keep_rows) {
    const std::size_t next = text.find('\n', pos + 1);
    if (next == std::string::npos) break;  // a partial last line is dropped
    pos = next;
    ++rows;
  }
  const std::string kept = pos == std::string::npos ? std::string(timeseries_header()) + "\n" : text.substr(0, pos + 1);
  const IoStatus s = start(path, kept);
  if (s != IoStatus::kOk) return s;
  rows_ = rows;
  return IoStatus::kOk;
}

IoStatus TimeseriesWriter::write(const TimeseriesRow& r) {
  if (!f_) return IoStatus::kOpenFailed;
  std::ostringstream s;
  s << r.step << ',' << format_double(r.t_s) << ',' << to_string(r.phase) << ',' << format_double(r.u_z_m) << ','
    << format_double(r.h_m) << ',' << format_double(r.top_force_N) << ',' << format_double(r.applied_load_N) << ','
    << format_double(r.fracture_area_m2) << ',' << format_double(r.kinetic_energy_J) << ',' << r.grains << ','
    << r.contacts << ',' << r.active_contacts << ',' << r.gs_iterations << ',' << r.breaks << '\n';
  const std::string line = s.str();
  if (std::fwrite(line.data(), 1, line.size(), f_) != line.size() || std::fflush(f_) != 0)
    return IoStatus::kWriteFailed;
  ++rows_;
  return IoStatus::kOk;
}

// ---------------------------------------------------------------- snapshots

std::string wall_name(std::int64_t id) {
  switch (id) {
    case kBottomPlate: return "bottom";
    case kTopPlate: return "top";
    case kCylinder: return "cylinder";
    default: return "wall" + std::to_string(id);
  }
}

std::string fragments_csv(const World& world) {
  std::ostringstream s;
  s << "id,generation,volume_m3,diameter_m,eq_diameter_m,coordination,x_m,y_m,z_m\n";
  for (const FragmentRecord& r : fragment_table(world))
    s << r.id << ',' << r.generation << ',' << format_double(r.volume_m3) << ',' << format_double(r.diameter_m) << ','
      << format_double(r.eq_diameter_m) << ',' << r.coordination << ',' << format_double(r.position.x()) << ','
      << format_double(r.position.y()) << ',' << format_double(r.position.z()) << '\n';
  return s.str();
}

std::string contacts_csv(const World& world) {
  std::ostringstream s;
  s << "i,j,nx,ny,nz,normal_force_N,generation_i,generation_j\n";
  // Every pair in the problem, also those without force this step (normal_force_N = 0), so that the
  // table is the contact network; filter on normal_force_N > 0 for the force network.
  for (const ContactPairRecord& r : contact_pairs(world, false)) {
    const std::string i = r.id_a < 0 ? wall_name(r.id_a) : std::to_string(r.id_a);
    const std::string j = r.id_b < 0 ? wall_name(r.id_b) : std::to_string(r.id_b);
    s << i << ',' << j << ',' << format_double(r.normal.x()) << ',' << format_double(r.normal.y()) << ','
      << format_double(r.normal.z()) << ',' << format_double(r.normal_force_N) << ',' << r.generation_a << ','
      << r.generation_b << '\n';
  }
  return s.str();
}

IoStatus write_snapshot(const std::string& dir, const std::string& tag, const World& world) {
  const IoStatus a = write_file_atomic(dir + "/fragments_" + tag + ".csv", fragments_csv(world), Durability::kNoFsync);
  if (a != IoStatus::kOk) return a;
  return write_file_atomic(dir + "/contacts_" + tag + ".csv", contacts_csv(world), Durability::kNoFsync);
}

// ---------------------------------------------------------------- summary

nlohmann::json make_summary(const Simulation& sim, const SummaryInfo& info) {
  const World& w = sim.world();
  const StepCounters& k = info.counters;
  nlohmann::json j;
  j["complete"] = info.complete;
  j["status"] = info.status;
  if (!sim.stop_detail().empty()) j["stop_detail"] = sim.stop_detail();
  j["stop_reason"] = info.status;
  if (!info.failure.empty()) j["failure"] = info.failure;
  j["version"] = info.version;
  j["scene"] = info.scene;
  j["seed"] = sim.scene().seed;
  j["wall_time_s"] = info.wall_time_s;
  j["simulated_time_s"] = jd(w.time());
  j["steps"] = w.step_count();
  j["phase"] = to_string(sim.phase());
  j["loading_steps"] = sim.loading_steps();
  j["load_start_time_s"] = jd(sim.load_start_time());
  const double steps = static_cast<double>(std::max<std::int64_t>(1, k.steps));
  j["solver"] = {{"steps_counted", k.steps},
                 {"total_gs_iterations", k.total_gs_iterations},
                 {"mean_gs_iterations", static_cast<double>(k.total_gs_iterations) / steps},
                 {"max_gs_iterations", k.max_gs_iterations},
                 {"total_newton_iterations", k.total_newton_iterations},
                 {"mean_newton_iterations", static_cast<double>(k.total_newton_iterations) / steps},
                 {"unconverged_steps", k.unconverged_steps},
                 {"capped_steps", k.capped_steps},
                 {"stalled_steps", k.stalled_steps},
                 {"failed_steps", k.failed_steps},
                 {"max_residual", jd(k.max_residual)},
                 {"mean_contacts", static_cast<double>(k.total_contacts) / steps},
                 {"narrow_phase_failures", k.contact_failures}};
  std::int64_t done = 0, refused = 0;
  for (const BreakEvent& e : sim.breaks()) (e.split_done ? done : refused) += 1;
  j["counts"] = {{"grains", w.bodies().size()},
                 {"contacts", w.contacts().size()},
                 {"breaks", done},
                 {"refused_splits", refused},
                 {"removed_grains", k.removed_grains},
                 {"fracture_area_m2", jd(sim.fracture_area())}};
  if (const PackingFraction pf = packing_fraction(w); pf.valid) {
    j["packing_fraction"] = {{"overall", jd(pf.overall)}, {"bulk", jd(pf.bulk)}, {"bed_height_m", jd(pf.bed_height_m)},
                             {"cut_failures", pf.cut_failures}};
  } else {
    j["packing_fraction"] = nullptr;
  }
  if (const auto& fb = sim.first_break()) {
    j["first_break"] = {{"time_s", jd(fb->time_s)},       {"step", fb->step},
                        {"top_force_N", jd(fb->top_force_N)}, {"sigma_zz_Pa", jd(fb->sigma_zz_Pa)},
                        {"diameter_m", jd(fb->diameter_m)}, {"mode", to_string(fb->mode)},
                        {"parent_id", fb->parent_id},       {"generation", fb->generation},
                        {"split_done", fb->split_done},     {"split_status", to_string(fb->split_status)}};
  } else {
    j["first_break"] = nullptr;
  }
  nlohmann::json bodies = nlohmann::json::array();
  for (const Body& b : w.bodies()) {
    const Quat& q = b.pose.rotation;
    // d as everywhere in the outputs: the smallest enclosing sphere (fragments_*.csv, first_break).
    const double d = circumscribed_diameter(b.shape->vertices(), b.diameter);
    bodies.push_back({{"id", b.id},
                      {"generation", b.generation},
                      {"position", jv(b.pose.translation)},
                      {"orientation_wxyz", {jd(q.w()), jd(q.x()), jd(q.y()), jd(q.z())}},
                      {"velocity", jv(b.velocity)},
                      {"angular_velocity", jv(b.angular_velocity)},
                      {"volume_m3", jd(b.volume)},
                      {"diameter_m", jd(d)}});
  }
  j["bodies"] = bodies;
  const bool plate = w.walls().top_mode != TopPlateMode::kOff;
  j["plate"] = {{"present", plate},
                {"height_m", plate ? jd(sim.plate_height()) : nlohmann::json(nullptr)},
                {"displacement_m", jd(sim.plate_displacement())},
                {"start_height_m", plate ? jd(sim.plate_start_height()) : nlohmann::json(nullptr)},
                {"top_force_N", jd(sim.top_force())},
                {"applied_load_N", jd(sim.applied_load())}};
  return j;
}

}  // namespace crush::io
