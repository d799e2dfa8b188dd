#include "app/io/checkpoint.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <type_traits>
#include <utility>

#include "solver/common/fnv1a.h"

namespace crush::io {

const char* to_string(CheckpointStatus s) {
  switch (s) {
    case CheckpointStatus::kOk: return "ok";
    case CheckpointStatus::kNotFound: return "not_found";
    case CheckpointStatus::kBadMagic: return "bad_magic";
    case CheckpointStatus::kBadVersion: return "bad_version";
    case CheckpointStatus::kForeignEndian: return "foreign_endian";
    case CheckpointStatus::kTruncated: return "truncated";
    case CheckpointStatus::kChecksum: return "checksum_mismatch";
    case CheckpointStatus::kCorrupt: return "corrupt";
    case CheckpointStatus::kWriteFailed: return "write_failed";
  }
  return "unknown";
}

namespace {

// The checkpoint lists every field of these structs by hand. When one grows, its size changes and the
// build stops here: add the field to encode/decode below and bump kCheckpointVersion.
static_assert(sizeof(World::State) == 6 * 8, "World::State changed: update checkpoint.cpp");
static_assert(sizeof(Simulation::State) == 64, "Simulation::State changed: update checkpoint.cpp");
static_assert(sizeof(BreakEvent) == 88, "BreakEvent changed: update checkpoint.cpp");
static_assert(sizeof(Body) == 224, "Body changed: update checkpoint.cpp");

constexpr char kMagic[8] = {'C', 'R', 'U', 'S', 'H', 'C', 'K', 'P'};
constexpr std::uint32_t kEndianMarker = 0x01020304u;
// Sanity bounds against a corrupt count allocating the machine away.
constexpr std::uint64_t kMaxCount = std::uint64_t{1} << 32;

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void put_vec3(const Vec3& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    buf_.append(s);
  }
  std::string& bytes() { return buf_; }

 private:
  std::string buf_;
};

struct ReadFailure {
  CheckpointStatus status;
  std::string what;
};

class Reader {
 public:
  Reader(const char* data, std::size_t n) : p_(data), n_(n) {}
  template <class T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (pos_ + sizeof(T) > n_) throw ReadFailure{CheckpointStatus::kTruncated, what};
    T v;
    std::memcpy(&v, p_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  Vec3 get_vec3(const char* what) {
    const double x = get<double>(what), y = get<double>(what), z = get<double>(what);
    return Vec3(x, y, z);
  }
  std::uint64_t get_count(const char* what) {
    const auto c = get<std::uint64_t>(what);
    if (c > kMaxCount || c > n_ - pos_ + 1) throw ReadFailure{CheckpointStatus::kCorrupt, what};
    return c;
  }
  std::string get_string(const char* what) {
    const std::uint64_t len = get_count(what);
    if (pos_ + len > n_) throw ReadFailure{CheckpointStatus::kTruncated, what};
    std::string s(p_ + pos_, static_cast<std::size_t>(len));
    pos_ += static_cast<std::size_t>(len);
    return s;
  }
  std::size_t position() const { return pos_; }

 private:
  const char* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

template <class E>
E get_enum(Reader& r, E last, const char* what) {
  const auto v = r.get<std::uint8_t>(what);
  if (v > static_cast<std::uint8_t>(last)) throw ReadFailure{CheckpointStatus::kCorrupt, what};
  return static_cast<E>(v);
}

void put_body(Writer& w, const Body& b) {
  w.put(b.id);
  w.put(static_cast<std::int32_t>(b.generation));
  w.put(b.volume);
  w.put(b.mass);
  w.put_vec3(b.inertia);
  w.put(b.diameter);
  w.put(b.radius);
  w.put(b.pose.rotation.w());
  w.put(b.pose.rotation.x());
  w.put(b.pose.rotation.y());
  w.put(b.pose.rotation.z());
  w.put_vec3(b.pose.translation);
  w.put_vec3(b.velocity);
  w.put_vec3(b.angular_velocity);
  w.put(static_cast<std::uint8_t>(b.pf_sample.has_value()));
  w.put(b.pf_sample.value_or(0.0));
  const ConvexPolyhedron& s = *b.shape;
  w.put(static_cast<std::uint64_t>(s.vertex_count()));
  for (const Vec3& v : s.vertices()) w.put_vec3(v);
  const auto faces = s.face_lists();
  w.put(static_cast<std::uint64_t>(faces.size()));
  for (const auto& f : faces) {
    w.put(static_cast<std::uint64_t>(f.size()));
    for (int i : f) w.put(static_cast<std::int32_t>(i));
  }
  for (int f = 0; f < s.face_count(); ++f) {
    w.put_vec3(s.face_normal(f));
    w.put(s.face_offset(f));
  }
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

void get_body(Reader& r, Body& b, StoredPlanes& planes, std::uint8_t& exact) {
  b.id = r.get<std::int64_t>("body.id");
  b.generation = r.get<std::int32_t>("body.generation");
  b.volume = r.get<double>("body.volume");
  b.mass = r.get<double>("body.mass");
  b.inertia = r.get_vec3("body.inertia");
  b.diameter = r.get<double>("body.diameter");
  b.radius = r.get<double>("body.radius");
  const double qw = r.get<double>("body.pose"), qx = r.get<double>("body.pose"), qy = r.get<double>("body.pose"),
               qz = r.get<double>("body.pose");
  b.pose.rotation = Quat(qw, qx, qy, qz);  // the stored coefficients as they are: no renormalisation
  b.pose.translation = r.get_vec3("body.pose");
  b.velocity = r.get_vec3("body.velocity");
  b.angular_velocity = r.get_vec3("body.angular_velocity");
  const auto has_pf = r.get<std::uint8_t>("body.pf_sample");
  const double pf = r.get<double>("body.pf_sample");
  if (has_pf > 1) throw ReadFailure{CheckpointStatus::kCorrupt, "body.pf_sample"};
  if (has_pf) b.pf_sample = pf;
  else b.pf_sample.reset();
  const std::uint64_t nv = r.get_count("shape.vertices");
  std::vector<Vec3> verts(static_cast<std::size_t>(nv));
  for (auto& v : verts) v = r.get_vec3("shape.vertices");
  const std::uint64_t nf = r.get_count("shape.faces");
  std::vector<std::vector<int>> faces(static_cast<std::size_t>(nf));
  for (auto& f : faces) {
    const std::uint64_t k = r.get_count("shape.face");
    f.resize(static_cast<std::size_t>(k));
    for (int& i : f) i = r.get<std::int32_t>("shape.face");
  }
  planes.normals.resize(static_cast<std::size_t>(nf));
  planes.offsets.resize(static_cast<std::size_t>(nf));
  for (std::size_t f = 0; f < nf; ++f) {
    planes.normals[f] = r.get_vec3("shape.planes");
    planes.offsets[f] = r.get<double>("shape.planes");
  }
  ConvexPolyhedron shape;
  if (ConvexPolyhedron::from_faces(verts, faces, shape) != GeometryStatus::kOk)
    throw ReadFailure{CheckpointStatus::kCorrupt, "shape of body " + std::to_string(b.id)};
  exact = 1;
  for (int f = 0; f < shape.face_count(); ++f) {
    const auto fi = static_cast<std::size_t>(f);
    for (int k = 0; k < 3; ++k)
      if (!same_bits(shape.face_normal(f)[k], planes.normals[fi][k])) exact = 0;
    if (!same_bits(shape.face_offset(f), planes.offsets[fi])) exact = 0;
  }
  // Planes rotated in floating point (fragments): take the stored ones, which are the same planes to the
  // last bits, so that the resumed run sees the very shape it had.
  if (!exact && shape.adopt_face_planes(planes.normals, planes.offsets) == GeometryStatus::kOk) exact = 1;
  b.shape = std::make_shared<const ConvexPolyhedron>(std::move(shape));
}

void put_event(Writer& w, const BreakEvent& e) {
  w.put(e.time_s);
  w.put(e.step);
  w.put(e.parent_id);
  w.put(static_cast<std::int32_t>(e.generation));
  w.put(static_cast<std::uint8_t>(e.mode));
  w.put(e.sigma_eff_Pa);
  w.put(e.sigma_critical_Pa);
  w.put(e.sigma_zz_Pa);
  w.put(e.diameter_m);
  w.put(e.top_force_N);
  w.put(e.cut_area_m2);
  w.put(static_cast<std::uint8_t>(e.split_done));
  w.put(static_cast<std::uint8_t>(e.split_status));
}

BreakEvent get_event(Reader& r) {
  BreakEvent e;
  e.time_s = r.get<double>("event.time_s");
  e.step = r.get<std::int64_t>("event.step");
  e.parent_id = r.get<std::int64_t>("event.parent_id");
  e.generation = r.get<std::int32_t>("event.generation");
  e.mode = get_enum(r, FailureMode::kShear, "event.mode");
  e.sigma_eff_Pa = r.get<double>("event.sigma_eff");
  e.sigma_critical_Pa = r.get<double>("event.sigma_critical");
  e.sigma_zz_Pa = r.get<double>("event.sigma_zz");
  e.diameter_m = r.get<double>("event.diameter");
  e.top_force_N = r.get<double>("event.top_force");
  e.cut_area_m2 = r.get<double>("event.cut_area");
  const auto done = r.get<std::uint8_t>("event.split_done");
  if (done > 1) throw ReadFailure{CheckpointStatus::kCorrupt, "event.split_done"};
  e.split_done = done != 0;
  e.split_status = get_enum(r, SplitStatus::kDegenerateHull, "event.split_status");
  return e;
}

template <class T>
void put_bytes_vector(Writer& w, const std::vector<T>& v) {
  w.put(static_cast<std::uint64_t>(v.size()));
  for (const T& x : v) w.put(x);
}

void put_warm(Writer& w, const World::WarmStartState& ws) {
  w.put(static_cast<std::uint64_t>(ws.impulses.size()));
  for (const auto& m : ws.impulses) {
    w.put(m.id_a);
    w.put(m.id_b);
    w.put_vec3(m.point_in_b);
    w.put_vec3(m.impulse_world);
  }
  w.put(ws.dt);
  w.put(static_cast<std::uint64_t>(ws.planes.size()));
  for (const auto& p : ws.planes) {
    w.put(p.id_a);
    w.put(p.id_b);
    const CommonPlaneCache& c = p.cache;   // field by field: no padding bytes in the file
    w.put(static_cast<std::uint8_t>(c.valid));
    w.put_vec3(c.normal_in_a);
    w.put(c.feature_a);
    w.put(c.feature_b);
    w.put(static_cast<std::int32_t>(c.feature_kind));
    w.put(c.simplex_count);
    w.put(c.simplex_a);
    w.put(c.simplex_b);
    w.put(c.polytope_vertices);
    w.put(c.polytope_faces);
    w.put(c.polytope_a);
    w.put(c.polytope_b);
    w.put(c.polytope_face);
    w.put(c.manifold_vertex_a);
    w.put(c.manifold_vertex_b);
    w.put(c.manifold_faces_a_count);
    w.put(c.manifold_faces_b_count);
    w.put(c.manifold_faces_a);
    w.put(c.manifold_faces_b);
  }
}

void get_warm(Reader& r, World::WarmStartState& ws) {
  ws.impulses.resize(static_cast<std::size_t>(r.get_count("warm.impulses")));
  for (auto& m : ws.impulses) {
    m.id_a = r.get<std::int64_t>("warm.impulses");
    m.id_b = r.get<std::int64_t>("warm.impulses");
    m.point_in_b = r.get_vec3("warm.impulses");
    m.impulse_world = r.get_vec3("warm.impulses");
  }
  ws.dt = r.get<double>("warm.dt");
  if (!(ws.dt >= 0.0)) throw ReadFailure{CheckpointStatus::kCorrupt, "warm.dt"};
  ws.planes.resize(static_cast<std::size_t>(r.get_count("warm.planes")));
  for (auto& p : ws.planes) {
    p.id_a = r.get<std::int64_t>("warm.planes");
    p.id_b = r.get<std::int64_t>("warm.planes");
    CommonPlaneCache& c = p.cache;
    const auto valid = r.get<std::uint8_t>("warm.planes.valid");
    if (valid > 1) throw ReadFailure{CheckpointStatus::kCorrupt, "warm.planes.valid"};
    c.valid = valid != 0;
    c.normal_in_a = r.get_vec3("warm.planes");
    c.feature_a = r.get<std::int32_t>("warm.planes");
    c.feature_b = r.get<std::int32_t>("warm.planes");
    const auto feature_kind = r.get<std::int32_t>("warm.planes.feature_kind");
    if (feature_kind < 0 || feature_kind > static_cast<std::int32_t>(kLastCommonPlaneFeature))
      throw ReadFailure{CheckpointStatus::kCorrupt, "warm.planes.feature_kind"};
    c.feature_kind = static_cast<CommonPlaneFeature>(feature_kind);
    c.simplex_count = r.get<std::int32_t>("warm.planes");
    c.simplex_a = r.get<decltype(c.simplex_a)>("warm.planes");
    c.simplex_b = r.get<decltype(c.simplex_b)>("warm.planes");
    c.polytope_vertices = r.get<std::int32_t>("warm.planes");
    c.polytope_faces = r.get<std::int32_t>("warm.planes");
    c.polytope_a = r.get<decltype(c.polytope_a)>("warm.planes");
    c.polytope_b = r.get<decltype(c.polytope_b)>("warm.planes");
    c.polytope_face = r.get<decltype(c.polytope_face)>("warm.planes");
    c.manifold_vertex_a = r.get<std::int32_t>("warm.planes");
    c.manifold_vertex_b = r.get<std::int32_t>("warm.planes");
    c.manifold_faces_a_count = r.get<std::int32_t>("warm.planes");
    c.manifold_faces_b_count = r.get<std::int32_t>("warm.planes");
    c.manifold_faces_a = r.get<decltype(c.manifold_faces_a)>("warm.planes");
    c.manifold_faces_b = r.get<decltype(c.manifold_faces_b)>("warm.planes");
    if (c.simplex_count < 0 || c.simplex_count > 4 || c.polytope_vertices < 0 ||
        c.polytope_vertices > CommonPlaneCache::kMaxPolytopeVertices || c.polytope_faces < 0 ||
        c.polytope_faces > CommonPlaneCache::kMaxPolytopeFaces || c.manifold_faces_a_count < 0 ||
        c.manifold_faces_a_count > CommonPlaneCache::kMaxVertexFaces || c.manifold_faces_b_count < 0 ||
        c.manifold_faces_b_count > CommonPlaneCache::kMaxVertexFaces)
      throw ReadFailure{CheckpointStatus::kCorrupt, "warm.planes (counts out of range)"};
  }
}

bool finite(double x) { return std::isfinite(x); }
bool finite(const Vec3& v) { return v.allFinite(); }

// The decoded state checked as strictly as a scene file: a checkpoint whose contents were changed and
// whose checksum was recomputed must not give a "complete" run from NaN positions, nor hang on replaying
// 2^62 RNG draws. Returns the first field out of range (empty: all in range). Scalars of the run state
// that may be infinite in a valid run (a plate that is off) are only refused as NaN; every body's mass
// properties, pose, velocities and vertices must be finite, and its masses and sizes positive.
std::string state_out_of_range(const Checkpoint& c) {
  const auto num = [](double x) { return std::to_string(x); };
  const Simulation::State& s = c.sim;
  const World::State& w = c.world;
  if (!finite(w.time) || w.time < 0.0) return "world.time = " + num(w.time) + " (finite, >= 0)";
  if (w.steps < 0) return "world.steps = " + std::to_string(w.steps) + " (>= 0)";
  if (w.next_id < 0 || static_cast<std::uint64_t>(w.next_id) > kMaxCount)
    return "world.next_id = " + std::to_string(w.next_id) + " (0 to 2^32)";
  for (const auto& [name, x] : {std::pair<const char*, double>{"world.top_z", w.top_z}, {"world.top_v", w.top_v},
                                {"world.top_target_z", w.top_target_z}, {"sim.fracture_area", s.fracture_area},
                                {"sim.load_start_time", s.load_start_time},
                                {"sim.plate_start_height", s.plate_start_height},
                                {"sim.last_top_force", s.last_top_force}})
    if (std::isnan(x)) return std::string(name) + " is NaN";
  if (!(s.fracture_area >= 0.0)) return "sim.fracture_area = " + num(s.fracture_area) + " (>= 0)";
  if (s.loading_steps < 0 || s.loading_steps > w.steps)
    return "sim.loading_steps = " + std::to_string(s.loading_steps) + " (0 to world.steps " + std::to_string(w.steps) + ")";
  if (s.settled_steps < 0) return "sim.settled_steps = " + std::to_string(s.settled_steps) + " (>= 0)";
  // The breakage stream draws once per grain state (a redraw has probability 2^-53): allow 64 per body id
  // ever given per step taken, far above any real run and far below what would hang the replay.
  const long double draw_bound = 64.0L * (static_cast<long double>(w.next_id) + 1.0L) * (static_cast<long double>(w.steps) + 1.0L);
  if (static_cast<long double>(s.rng_state_draws) > std::min(draw_bound, static_cast<long double>(std::uint64_t{1} << 36)))
    return "sim.rng_state_draws = " + std::to_string(s.rng_state_draws) + " (more than 64 per body and step)";
  for (const Body& b : c.bodies) {
    const std::string at = "body " + std::to_string(b.id);
    if (b.id < 0 || b.id >= w.next_id) return at + ": id outside 0 to world.next_id " + std::to_string(w.next_id);
    if (b.generation < 0) return at + ": generation " + std::to_string(b.generation) + " (>= 0)";
    if (!finite(b.mass) || b.mass <= 0.0) return at + ": mass = " + num(b.mass) + " (finite, > 0)";
    if (!finite(b.volume) || b.volume <= 0.0) return at + ": volume = " + num(b.volume) + " (finite, > 0)";
    if (!finite(b.inertia) || !(b.inertia.minCoeff() > 0.0)) return at + ": inertia not finite and positive";
    if (!finite(b.diameter) || b.diameter <= 0.0 || !finite(b.radius) || b.radius <= 0.0)
      return at + ": diameter or radius not finite and positive";
    const Quat& q = b.pose.rotation;
    if (!std::isfinite(q.norm()) || std::abs(q.norm() - 1.0) > 1e-6) return at + ": rotation not a unit quaternion";
    if (!finite(b.pose.translation)) return at + ": position not finite";
    if (!finite(b.velocity) || !finite(b.angular_velocity)) return at + ": velocity not finite";
    if (b.pf_sample && !finite(*b.pf_sample)) return at + ": pf_sample not finite";
    for (const Vec3& v : b.shape->vertices())
      if (!finite(v)) return at + ": shape vertex not finite";
  }
  for (const BreakEvent& e : c.events)
    if (!finite(e.time_s) || e.time_s < 0.0 || e.step < 0 || e.step > w.steps || e.parent_id < 0 ||
        e.parent_id >= w.next_id || e.generation < 0)
      return "break event of body " + std::to_string(e.parent_id) + " at step " + std::to_string(e.step) +
             ": time, step, body or generation out of range";
  for (const auto& m : c.warm.impulses)
    if (!finite(m.point_in_b) || !finite(m.impulse_world)) return "warm.impulses not finite";
  const RunnerState& rs = c.runner;
  if (rs.timeseries_rows < 0) return "runner.timeseries_rows = " + std::to_string(rs.timeseries_rows) + " (>= 0)";
  if (rs.loop.last_row_step > w.steps) return "loop.last_row_step after world.steps";
  for (const PvdEntry& e : rs.vtk_frames)
    if (e.frame < 0 || !finite(e.time_s)) return "runner.vtk_frames out of range";
  const StepCounters& k = rs.loop.counters;
  for (std::int64_t x : {k.steps, k.total_gs_iterations, k.max_gs_iterations, k.unconverged_steps, k.capped_steps,
                         k.stalled_steps, k.failed_steps, k.total_newton_iterations, k.total_contacts,
                         k.contact_failures, k.removed_grains})
    if (x < 0) return "counters: a negative count";
  if (!finite(rs.wall_time_s) || rs.wall_time_s < 0.0) return "runner.wall_time_s = " + num(rs.wall_time_s) + " (finite, >= 0)";
  return {};
}

}  // namespace

std::string encode_checkpoint(const Checkpoint& c) {
  Writer w;
  w.bytes().append(kMagic, sizeof kMagic);
  w.put(kCheckpointVersion);
  w.put(kEndianMarker);
  const std::size_t payload_start = w.bytes().size();
  w.put_string(c.scene_toml);
  // Simulation::State
  w.put(static_cast<std::uint8_t>(c.sim.phase));
  w.put(static_cast<std::uint8_t>(c.sim.status));
  w.put(c.sim.fracture_area);
  w.put(c.sim.load_start_time);
  w.put(c.sim.plate_start_height);
  w.put(c.sim.last_top_force);
  w.put(c.sim.loading_steps);
  w.put(static_cast<std::int32_t>(c.sim.settled_steps));
  w.put(c.sim.rng_state_draws);
  // World::State
  w.put(c.world.time);
  w.put(c.world.steps);
  w.put(c.world.top_z);
  w.put(c.world.top_v);
  w.put(c.world.top_target_z);
  w.put(c.world.next_id);
  // Bodies and events
  w.put(static_cast<std::uint64_t>(c.bodies.size()));
  for (const Body& b : c.bodies) put_body(w, b);
  w.put(static_cast<std::uint64_t>(c.events.size()));
  for (const BreakEvent& e : c.events) put_event(w, e);
  put_warm(w, c.warm);
  // Runner and run loop
  const RunnerState& rs = c.runner;
  w.put(rs.timeseries_rows);
  w.put(rs.loop.last_row_step);
  put_bytes_vector(w, rs.loop.height_done);
  put_bytes_vector(w, rs.loop.load_done);
  w.put(static_cast<std::uint64_t>(rs.vtk_frames.size()));
  for (const PvdEntry& e : rs.vtk_frames) {
    w.put(e.frame);
    w.put(e.time_s);
  }
  const StepCounters& k = rs.loop.counters;
  w.put(k.steps);
  w.put(k.total_gs_iterations);
  w.put(k.max_gs_iterations);
  w.put(k.unconverged_steps);
  w.put(k.capped_steps);
  w.put(k.stalled_steps);
  w.put(k.failed_steps);
  w.put(k.total_newton_iterations);
  w.put(k.max_residual);
  w.put(k.total_contacts);
  w.put(k.contact_failures);
  w.put(k.removed_grains);
  w.put(rs.wall_time_s);
  const std::string& b = w.bytes();
  w.put(fnv1a(b.data() + payload_start, b.size() - payload_start));
  return w.bytes();
}

CheckpointStatus decode_checkpoint(const std::string& bytes, Checkpoint& out, std::string& why) {
  const std::size_t header = sizeof kMagic + 2 * sizeof(std::uint32_t);
  if (bytes.size() < header + sizeof(std::uint64_t)) {
    why = "file shorter than the header";
    return bytes.size() >= sizeof kMagic && std::memcmp(bytes.data(), kMagic, sizeof kMagic) == 0
               ? CheckpointStatus::kTruncated
               : CheckpointStatus::kBadMagic;
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    why = "not a crushbench checkpoint";
    return CheckpointStatus::kBadMagic;
  }
  std::uint32_t version = 0, endian = 0;
  std::memcpy(&version, bytes.data() + sizeof kMagic, sizeof version);
  std::memcpy(&endian, bytes.data() + sizeof kMagic + sizeof version, sizeof endian);
  if (endian != kEndianMarker) {
    why = "byte order of another machine";
    return CheckpointStatus::kForeignEndian;
  }
  if (version != kCheckpointVersion) {
    why = "format version " + std::to_string(version) + ", this program reads " + std::to_string(kCheckpointVersion);
    return CheckpointStatus::kBadVersion;
  }
  const std::size_t payload_end = bytes.size() - sizeof(std::uint64_t);
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + payload_end, sizeof stored);
  if (fnv1a(bytes.data() + header, payload_end - header) != stored) {
    why = "checksum of the contents does not match (truncated or modified file)";
    return CheckpointStatus::kChecksum;
  }
  Checkpoint c;
  try {
    Reader r(bytes.data() + header, payload_end - header);
    c.scene_toml = r.get_string("scene");
    c.sim.phase = get_enum(r, Phase::kLoading, "sim.phase");  // the run phase: never kDone
    c.sim.status = get_enum(r, RunStatus::kGrainOutside, "sim.status");
    c.sim.fracture_area = r.get<double>("sim.fracture_area");
    c.sim.load_start_time = r.get<double>("sim.load_start_time");
    c.sim.plate_start_height = r.get<double>("sim.plate_start_height");
    c.sim.last_top_force = r.get<double>("sim.last_top_force");
    c.sim.loading_steps = r.get<std::int64_t>("sim.loading_steps");
    c.sim.settled_steps = r.get<std::int32_t>("sim.settled_steps");
    c.sim.rng_state_draws = r.get<std::uint64_t>("sim.rng_state_draws");
    c.world.time = r.get<double>("world.time");
    c.world.steps = r.get<std::int64_t>("world.steps");
    c.world.top_z = r.get<double>("world.top_z");
    c.world.top_v = r.get<double>("world.top_v");
    c.world.top_target_z = r.get<double>("world.top_target_z");
    c.world.next_id = r.get<std::int64_t>("world.next_id");
    const std::uint64_t nb = r.get_count("bodies");
    c.bodies.resize(static_cast<std::size_t>(nb));
    c.stored_planes.resize(static_cast<std::size_t>(nb));
    c.planes_exact.resize(static_cast<std::size_t>(nb));
    for (std::size_t i = 0; i < nb; ++i) get_body(r, c.bodies[i], c.stored_planes[i], c.planes_exact[i]);
    const std::uint64_t ne = r.get_count("events");
    for (std::size_t i = 0; i < ne; ++i) c.events.push_back(get_event(r));
    get_warm(r, c.warm);
    RunnerState& rs = c.runner;
    rs.timeseries_rows = r.get<std::int64_t>("runner.timeseries_rows");
    rs.loop.last_row_step = r.get<std::int64_t>("loop.last_row_step");
    rs.loop.height_done.resize(static_cast<std::size_t>(r.get_count("loop.height_done")));
    for (auto& x : rs.loop.height_done) x = r.get<std::uint8_t>("loop.height_done");
    rs.loop.load_done.resize(static_cast<std::size_t>(r.get_count("loop.load_done")));
    for (auto& x : rs.loop.load_done) x = r.get<std::uint8_t>("loop.load_done");
    rs.vtk_frames.resize(static_cast<std::size_t>(r.get_count("runner.vtk_frames")));
    for (auto& e : rs.vtk_frames) {
      e.frame = r.get<std::int64_t>("runner.vtk_frames");
      e.time_s = r.get<double>("runner.vtk_frames");
    }
    StepCounters& k = rs.loop.counters;
    k.steps = r.get<std::int64_t>("counters");
    k.total_gs_iterations = r.get<std::int64_t>("counters");
    k.max_gs_iterations = r.get<std::int64_t>("counters");
    k.unconverged_steps = r.get<std::int64_t>("counters");
    k.capped_steps = r.get<std::int64_t>("counters");
    k.stalled_steps = r.get<std::int64_t>("counters");
    k.failed_steps = r.get<std::int64_t>("counters");
    k.total_newton_iterations = r.get<std::int64_t>("counters");
    k.max_residual = r.get<double>("counters");
    k.total_contacts = r.get<std::int64_t>("counters");
    k.contact_failures = r.get<std::int64_t>("counters");
    k.removed_grains = r.get<std::int64_t>("counters");
    rs.wall_time_s = r.get<double>("runner.wall_time_s");
    if (r.position() != payload_end - header) {
      why = "trailing bytes after the contents";
      return CheckpointStatus::kCorrupt;
    }
    const std::string bad = state_out_of_range(c);
    if (!bad.empty()) {
      why = "state out of range: " + bad;
      return CheckpointStatus::kCorrupt;
    }
  } catch (const ReadFailure& f) {
    why = f.what;
    return f.status;
  }
  out = std::move(c);
  return CheckpointStatus::kOk;
}

CheckpointStatus write_checkpoint(const std::string& path, const Checkpoint& c) {
  return write_file_atomic(path, encode_checkpoint(c)) == IoStatus::kOk ? CheckpointStatus::kOk
                                                                         : CheckpointStatus::kWriteFailed;
}

CheckpointStatus read_checkpoint(const std::string& path, Checkpoint& out, std::string& why) {
  std::string bytes;
  if (read_whole_file(path, bytes) != IoStatus::kOk) {
    why = "no checkpoint at '" + path + "'";
    return CheckpointStatus::kNotFound;
  }
  return decode_checkpoint(bytes, out, why);
}

}  // namespace crush::io
