#include "solver/dynamics/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crush {

const char* to_string(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kNotConverged: return "not_converged";
    case StepStatus::kSolverFailed: return "solver_failed";
    case StepStatus::kNonFiniteState: return "non_finite_state";
    case StepStatus::kContactFailed: return "contact_failed";
  }
  return "unknown";
}

namespace {

// Contact frame [n, t1, t2] with a deterministic tangent: t1 from the world axis least aligned with n.
Mat3 contact_frame(const Vec3& n) {
  const Vec3 a = n.cwiseAbs();
  Vec3 e = Vec3::UnitX();
  if (a.y() <= a.x() && a.y() <= a.z()) e = Vec3::UnitY();
  else if (a.z() <= a.x() && a.z() <= a.y()) e = Vec3::UnitZ();
  const Vec3 t1 = n.cross(e).normalized();
  Mat3 f;
  f.col(0) = n;
  f.col(1) = t1;
  f.col(2) = n.cross(t1);
  return f;
}

Mat3 skew(const Vec3& r) {
  Mat3 s;
  s << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  return s;
}

Quat integrate_rotation(const Quat& q, const Vec3& omega, double dt) {
  const double angle = omega.norm() * dt;
  if (!(angle > 0.0)) return q;
  Quat dq(Eigen::AngleAxisd(angle, omega.normalized()));
  Quat out = dq * q;
  out.normalize();
  return out;
}

Aabb world_box(const Body& b, double inflate) {
  Aabb box;
  box.lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  box.hi = -box.lo;
  const Mat3 r = b.rotation();
  for (const Vec3& v : b.shape->vertices()) {
    const Vec3 x = r * v + b.pose.translation;
    box.lo = box.lo.cwiseMin(x);
    box.hi = box.hi.cwiseMax(x);
  }
  box.lo.array() -= inflate;
  box.hi.array() += inflate;
  return box;
}

}  // namespace

World::World(const WorldParams& params, const WallParams& walls) : params_(params), walls_(walls) {
  top_z_ = walls_.top_z;
  top_target_z_ = walls_.top_z;
  top_v_ = walls_.top_mode == TopPlateMode::kDisplacement ? -walls_.top_rate : 0.0;
}

int World::add_body(Body body) {
  body.id = next_id_++;
  bodies_.push_back(std::move(body));
  return static_cast<int>(bodies_.size()) - 1;
}

// The last step's contacts stay readable between steps (observers take their snapshots after the
// breakage that follows a step), so every edit of the body list keeps them consistent with it: the
// contacts of a body that is removed or replaced go (they belonged to a grain that no longer exists; its
// fragments get theirs at the next detection), and the indices above a removed body shift down with it.
// The warm start does not depend on this: it was taken by id at the end of the step.
void World::drop_contacts_of(int index) {
  contacts_.erase(std::remove_if(contacts_.begin(), contacts_.end(),
                                 [index](const Contact& c) { return c.b == index || c.a == index; }),
                  contacts_.end());
}

void World::remove_body(int index) {
  drop_contacts_of(index);
  for (Contact& c : contacts_) {
    if (!is_wall(c.a) && c.a > index) --c.a;
    if (c.b > index) --c.b;
  }
  if (static_cast<std::size_t>(index) < inv_inertia_world_.size())
    inv_inertia_world_.erase(inv_inertia_world_.begin() + index);
  bodies_.erase(bodies_.begin() + index);
  broad_phase_.reset();
}

int World::replace_with_pair(int index, Body first, Body second) {
  std::vector<Body> children;
  children.reserve(2);
  children.push_back(std::move(first));
  children.push_back(std::move(second));
  return replace_with(index, std::move(children))[1];
}

std::vector<int> World::replace_with(int index, std::vector<Body> children) {
  drop_contacts_of(index);
  std::vector<int> indices;
  indices.reserve(children.size());
  children[0].id = next_id_++;
  bodies_[static_cast<std::size_t>(index)] = std::move(children[0]);
  indices.push_back(index);
  broad_phase_.reset();
  for (std::size_t k = 1; k < children.size(); ++k) indices.push_back(add_body(std::move(children[k])));
  return indices;
}

double World::kinetic_energy() const {
  double e = 0.0;
  for (const Body& b : bodies_) e += b.kinetic_energy();
  return e;
}

void World::restore(const State& s, std::vector<Body> bodies) {
  time_ = s.time;
  steps_ = s.steps;
  top_z_ = s.top_z;
  top_v_ = s.top_v;
  top_target_z_ = s.top_target_z;
  next_id_ = s.next_id;
  bodies_ = std::move(bodies);
  contacts_.clear();
  plane_cache_.clear();
  remembered_.clear();
  broad_phase_.reset();
}

World::WarmStartState World::warm_start_state() const {
  WarmStartState w;
  for (const auto& [key, list] : remembered_)
    for (const Remembered& m : list) w.impulses.push_back({key.first, key.second, m.point_in_b, m.impulse_world});
  for (const auto& [key, cache] : plane_cache_) w.planes.push_back({key.first, key.second, cache});
  w.dt = remembered_dt_;
  return w;
}

void World::restore_warm_start(const WarmStartState& w) {
  remembered_.clear();
  plane_cache_.clear();
  for (const WarmStartState::Impulse& m : w.impulses)
    remembered_[{m.id_a, m.id_b}].push_back({m.point_in_b, m.impulse_world, false});
  for (const WarmStartState::Plane& p : w.planes) plane_cache_[{p.id_a, p.id_b}] = p.cache;
  remembered_dt_ = w.dt;
}

void World::detect_contacts(StepStats& stats) {
  contacts_.clear();
  const int n = static_cast<int>(bodies_.size());
  const double margin = params_.contact_margin;

  // Grain-grain candidates.
  std::vector<OverlapPair> pairs;
  if (params_.brute_force_pairs) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const Body& a = bodies_[static_cast<std::size_t>(i)];
        const Body& b = bodies_[static_cast<std::size_t>(j)];
        const double reach = a.radius + b.radius + margin * std::min(a.diameter, b.diameter);
        if ((a.pose.translation - b.pose.translation).squaredNorm() <= reach * reach) pairs.emplace_back(i, j);
      }
  } else {
    std::vector<Aabb> boxes(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Body& b = bodies_[static_cast<std::size_t>(i)];
      boxes[static_cast<std::size_t>(i)] = world_box(b, 0.5 * margin * b.diameter);
    }
    broad_phase_.update(boxes, pairs);
  }
  stats.candidate_pairs = static_cast<int>(pairs.size());

  // Narrow phase: independent per pair, so it runs on threads; each pair writes its own slot and the
  // slots are gathered in pair order, so the contact list is the same for any thread count.
  std::vector<CommonPlaneCache*> caches(pairs.size(), nullptr);
  if (params_.narrow_phase.warm_start)
    for (std::size_t k = 0; k < pairs.size(); ++k)
      caches[k] = &plane_cache_[{bodies_[static_cast<std::size_t>(pairs[k].first)].id,
                                 bodies_[static_cast<std::size_t>(pairs[k].second)].id}];
  std::vector<ContactResult> results(pairs.size());
  const int pair_count = static_cast<int>(pairs.size());
#pragma omp parallel for schedule(dynamic, 16) num_threads(std::max(1, params_.threads)) if (params_.threads > 1)
  for (int k = 0; k < pair_count; ++k) {
    const Body& a = bodies_[static_cast<std::size_t>(pairs[static_cast<std::size_t>(k)].first)];
    const Body& b = bodies_[static_cast<std::size_t>(pairs[static_cast<std::size_t>(k)].second)];
    results[static_cast<std::size_t>(k)] =
        common_plane_contact(*a.shape, a.pose, *b.shape, b.pose, params_.narrow_phase, caches[static_cast<std::size_t>(k)]);
  }

  auto push = [&](int ia, int ib, const ContactResult& r, double mu, double pair_margin) {
    for (int p = 0; p < r.point_count; ++p) {
      const ContactPoint& cp = r.points[static_cast<std::size_t>(p)];
      if (!(cp.gap < pair_margin)) continue;
      Contact c;
      c.a = ia;
      c.b = ib;
      c.id_a = is_wall(ia) ? ia : bodies_[static_cast<std::size_t>(ia)].id;
      c.id_b = bodies_[static_cast<std::size_t>(ib)].id;
      c.point = cp.position;
      c.frame = contact_frame(r.normal);
      c.gap = cp.gap;
      c.mu = mu;
      if (!is_wall(ia)) c.r_a = cp.position - bodies_[static_cast<std::size_t>(ia)].pose.translation;
      c.r_b = cp.position - bodies_[static_cast<std::size_t>(ib)].pose.translation;
      contacts_.push_back(c);
    }
  };

  // Walls first (per grain, in grain order), then grain pairs in pair order.
  for (int i = 0; i < n; ++i) {
    const Body& b = bodies_[static_cast<std::size_t>(i)];
    WallContactOptions wo;
    wo.margin = margin * b.diameter;
    const double zc = b.pose.translation.z();
    if (walls_.bottom_plate && zc - b.radius < walls_.bottom_z + wo.margin) {
      PlaneWall w{Vec3(0, 0, walls_.bottom_z), Vec3::UnitZ()};
      const ContactResult r = plane_wall_contact(*b.shape, b.pose, w, wo);
      if (r.status == ContactStatus::kOk) push(kBottomPlate, i, r, walls_.friction_plate, wo.margin);
      else ++stats.contact_failures;
    }
    if (walls_.top_mode != TopPlateMode::kOff && zc + b.radius > top_z_ - wo.margin) {
      PlaneWall w{Vec3(0, 0, top_z_), -Vec3::UnitZ()};
      const ContactResult r = plane_wall_contact(*b.shape, b.pose, w, wo);
      if (r.status == ContactStatus::kOk) push(kTopPlate, i, r, walls_.friction_plate, wo.margin);
      else ++stats.contact_failures;
    }
    if (walls_.cylinder) {
      const Vec3 d = b.pose.translation - walls_.cylinder_axis_point;
      if (std::hypot(d.x(), d.y()) + b.radius > walls_.cylinder_radius - wo.margin) {
        CylinderWall w{walls_.cylinder_axis_point, walls_.cylinder_radius};
        const ContactResult r = cylinder_wall_contact(*b.shape, b.pose, w, wo);
        if (r.status == ContactStatus::kOk) push(kCylinder, i, r, walls_.friction_cylinder, wo.margin);
        else ++stats.contact_failures;
      }
    }
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const ContactResult& r = results[k];
    const Body& a = bodies_[static_cast<std::size_t>(pairs[k].first)];
    const Body& b = bodies_[static_cast<std::size_t>(pairs[k].second)];
    if (r.status != ContactStatus::kOk) {
      ++stats.contact_failures;
      continue;
    }
    const double pair_margin = margin * std::min(a.diameter, b.diameter);
    if (r.gap < pair_margin) push(pairs[k].first, pairs[k].second, r, params_.friction, pair_margin);
  }
  // Drop caches of pairs no longer candidates (bounded memory, and deterministic: a map keyed by ids).
  if (params_.narrow_phase.warm_start && plane_cache_.size() > 2 * pairs.size() + 64) {
    std::map<std::pair<std::int64_t, std::int64_t>, CommonPlaneCache> kept;
    for (const auto& pr : pairs) {
      const auto key = std::make_pair(bodies_[static_cast<std::size_t>(pr.first)].id,
                                      bodies_[static_cast<std::size_t>(pr.second)].id);
      kept[key] = plane_cache_[key];
    }
    plane_cache_.swap(kept);
  }
}

double World::top_inverse_mass() const {
  if (walls_.top_mode == TopPlateMode::kForce) return 1.0 / walls_.top_mass;
  if (walls_.top_mode == TopPlateMode::kDisplacement && walls_.top_stiffness > 0.0) {
    const double k = walls_.top_stiffness, m = walls_.top_mass, dt = params_.dt;
    const double c = 2.0 * walls_.top_damping_ratio * std::sqrt(k * m);
    return 1.0 / (m + dt * dt * k + dt * c);
  }
  return 0.0;
}

Vec3 World::relative_velocity_local(const Contact& c) const {
  const Body& b = bodies_[static_cast<std::size_t>(c.b)];
  Vec3 u = b.velocity + b.angular_velocity.cross(c.r_b);
  if (!is_wall(c.a)) {
    const Body& a = bodies_[static_cast<std::size_t>(c.a)];
    u -= a.velocity + a.angular_velocity.cross(c.r_a);
  } else if (c.a == kTopPlate) {
    u -= Vec3(0, 0, top_v_);
  }
  return c.frame.transpose() * u;
}

void World::apply_impulse(const Contact& c, const Vec3& delta_local) {
  const Vec3 p = c.frame * delta_local;
  Body& b = bodies_[static_cast<std::size_t>(c.b)];
  b.velocity += p / b.mass;
  b.angular_velocity += inv_inertia_world_[static_cast<std::size_t>(c.b)] * c.r_b.cross(p);
  if (!is_wall(c.a)) {
    Body& a = bodies_[static_cast<std::size_t>(c.a)];
    a.velocity -= p / a.mass;
    a.angular_velocity -= inv_inertia_world_[static_cast<std::size_t>(c.a)] * c.r_a.cross(p);
  } else if (c.a == kTopPlate) {
    top_v_ -= p.z() * top_inverse_mass();
  }
}

// ------------------------------------------------------------------ the stages of a step
World::StepStart World::start_of_step() const {
  StepStart s;
  const std::size_t n = bodies_.size();
  s.v.resize(n);
  s.w.resize(n);
  s.pose.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.v[i] = bodies_[i].velocity;
    s.w[i] = bodies_[i].angular_velocity;
    s.pose[i] = bodies_[i].pose;
  }
  s.top_v = top_v_;
  return s;
}

void World::gap_biases() {
  const double dt = params_.dt, theta = params_.theta;
  inv_inertia_world_.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) inv_inertia_world_[i] = bodies_[i].inverse_inertia_world();
  for (Contact& c : contacts_) {
    const double un0 = relative_velocity_local(c).x();
    const double predicted = c.gap + dt * (1.0 - theta) * un0;
    c.bias = predicted > 0.0 ? predicted / (theta * dt) : params_.overlap_recovery * predicted / (theta * dt);
  }
}

void World::free_velocities() {
  const double dt = params_.dt, theta = params_.theta;
  const double t_theta = time_ + theta * dt;
  for (Body& b : bodies_) {
    b.velocity += dt * params_.gravity;
    const Mat3 iw = b.inertia_world();
    const Vec3 gyro = -b.angular_velocity.cross(iw * b.angular_velocity);
    b.angular_velocity += dt * (b.inverse_inertia_world() * gyro);
  }
  if (walls_.top_mode == TopPlateMode::kForce) {
    top_v_ += dt * (params_.gravity.z() - top_load(t_theta) / walls_.top_mass);
  } else if (servo()) {
    // Implicit spring-damper towards the end-of-step target: (m + dt^2 k + dt c) v+ = m v + dt k (z*+ - z)
    // + dt c v* (+ contact impulses, through top_inverse_mass()).
    const double k = walls_.top_stiffness, m = walls_.top_mass;
    const double c = 2.0 * walls_.top_damping_ratio * std::sqrt(k * m);
    const double target_next = top_target_z_ - dt * walls_.top_rate;
    top_v_ = (m * top_v_ + dt * k * (target_next - top_z_) + dt * c * (-walls_.top_rate)) * top_inverse_mass();
  } else if (walls_.top_mode == TopPlateMode::kDisplacement) {
    top_v_ = -walls_.top_rate;
  } else {
    top_v_ = 0.0;
  }
}

void World::assemble_problem() {
  // Body form: grain i is body i; a top plate that moves under the contact impulses (force control, or the
  // servo of displacement control) is body n with z as its only coupled coordinate.
  const int n = static_cast<int>(bodies_.size());
  const int m = static_cast<int>(contacts_.size());
  const double top_im = top_inverse_mass();
  const int plate = top_im > 0.0 ? n : -1;
  FrictionContactProblem& p = full_;
  p = FrictionContactProblem{};
  p.contacts = m;
  BodyForm& F = p.body_form;
  F.bodies = n + (plate >= 0 ? 1 : 0);
  F.inverse_mass.resize(static_cast<std::size_t>(F.bodies));
  for (int i = 0; i < n; ++i) {
    Mat6& im = F.inverse_mass[static_cast<std::size_t>(i)];
    im.setZero();
    im.topLeftCorner<3, 3>() = Mat3::Identity() / bodies_[static_cast<std::size_t>(i)].mass;
    im.bottomRightCorner<3, 3>() = inv_inertia_world_[static_cast<std::size_t>(i)];
  }
  // The plate's other five coordinates have zero Jacobian columns: any positive mass there.
  if (plate >= 0) F.inverse_mass[static_cast<std::size_t>(plate)] = Mat6::Identity() * top_im;
  F.body.resize(static_cast<std::size_t>(m));
  F.jacobian.resize(static_cast<std::size_t>(m));
  p.q.resize(3 * static_cast<Eigen::Index>(m));
  p.mu.resize(static_cast<std::size_t>(m));
  // u_c = C^T (v_b + w_b x r_b - v_a - w_a x r_a) + e e_N, with w x r = -[r]x w.
  auto grain_block = [](const Mat3& frame, const Vec3& r, double sign) {
    Mat36 J;
    J.leftCols<3>() = sign * frame.transpose();
    J.rightCols<3>() = -sign * frame.transpose() * skew(r);
    return J;
  };
  for (int k = 0; k < m; ++k) {
    const Contact& c = contacts_[static_cast<std::size_t>(k)];
    auto& bodies = F.body[static_cast<std::size_t>(k)];
    auto& J = F.jacobian[static_cast<std::size_t>(k)];
    bodies = {c.b, -1};
    J[0] = grain_block(c.frame, c.r_b, 1.0);
    J[1].setZero();
    if (!is_wall(c.a)) {
      bodies[1] = c.a;
      J[1] = grain_block(c.frame, c.r_a, -1.0);
    } else if (c.a == kTopPlate && plate >= 0) {
      bodies[1] = plate;
      J[1].col(2) = -c.frame.transpose() * Vec3::UnitZ();
    }
    Vec3 q = relative_velocity_local(c);   // the free velocities (impulses not yet applied)
    q.x() += c.bias;
    p.q.segment<3>(3 * k) = q;
    p.mu[static_cast<std::size_t>(k)] = c.mu;
  }
}

void World::warm_start_impulses(Eigen::VectorXd& r0) {
  const double dt = params_.dt;
  r0 = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(contacts_.size()));
  if (!params_.warm_start) return;
  for (std::size_t k = 0; k < contacts_.size(); ++k) {
    Contact& c = contacts_[k];
    // The nearest remembered point of the same pair within 0.1 d, each remembered point used once
    // (a manifold that gained a point must not count an old impulse twice).
    const auto it = remembered_.find({c.id_a, c.id_b});
    if (it == remembered_.end()) continue;
    const Body& b = bodies_[static_cast<std::size_t>(c.b)];
    const Vec3 pb = b.pose.apply_inverse(c.point);
    double best = 0.1 * b.diameter;
    best *= best;
    Remembered* pick = nullptr;
    for (Remembered& mem : it->second) {
      if (mem.used) continue;
      const double d2 = (mem.point_in_b - pb).squaredNorm();
      if (d2 < best) {
        best = d2;
        pick = &mem;
      }
    }
    if (!pick) continue;
    pick->used = true;
    // An impulse is a force times dt: when the step changed (deposition -> loading), rescale.
    const double scale = remembered_dt_ > 0.0 && remembered_dt_ != dt ? dt / remembered_dt_ : 1.0;
    r0.segment<3>(3 * static_cast<Eigen::Index>(k)) =
        project_on_coulomb_cone(c.frame.transpose() * (scale * pick->impulse_world), c.mu);
  }
}

namespace {

// The rows `keep` of a body-form problem (all bodies kept).
void extract_rows(const FrictionContactProblem& full, const std::vector<int>& keep, FrictionContactProblem& out) {
  const int m = static_cast<int>(keep.size());
  out.contacts = m;
  out.W_dense.resize(0, 0);
  out.W_blocks = BlockSparseMatrix3{};
  out.body_form.bodies = full.body_form.bodies;
  out.body_form.inverse_mass = full.body_form.inverse_mass;
  out.body_form.body.resize(static_cast<std::size_t>(m));
  out.body_form.jacobian.resize(static_cast<std::size_t>(m));
  out.q.resize(3 * static_cast<Eigen::Index>(m));
  out.mu.resize(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    const std::size_t c = static_cast<std::size_t>(keep[static_cast<std::size_t>(k)]);
    out.body_form.body[static_cast<std::size_t>(k)] = full.body_form.body[c];
    out.body_form.jacobian[static_cast<std::size_t>(k)] = full.body_form.jacobian[c];
    out.q.segment<3>(3 * k) = full.q.segment<3>(3 * static_cast<Eigen::Index>(c));
    out.mu[static_cast<std::size_t>(k)] = full.mu[c];
  }
}

// Normal velocity u_N = J v + q_N of every row of `full` for the body velocity changes v = M^-1 H^T r of the
// impulses r on the rows `rows` of `full`.
std::vector<double> normal_velocities(const FrictionContactProblem& full, const std::vector<int>& rows,
                                      const Eigen::VectorXd& r) {
  const BodyForm& F = full.body_form;
  std::vector<Vec6> f(static_cast<std::size_t>(F.bodies), Vec6::Zero());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t c = static_cast<std::size_t>(rows[k]);
    const Vec3 rc = r.segment<3>(3 * static_cast<Eigen::Index>(k));
    for (int i = 0; i < 2; ++i) {
      const int b = F.body[c][static_cast<std::size_t>(i)];
      if (b >= 0) f[static_cast<std::size_t>(b)].noalias() += F.jacobian[c][static_cast<std::size_t>(i)].transpose() * rc;
    }
  }
  for (int b = 0; b < F.bodies; ++b) f[static_cast<std::size_t>(b)] = F.inverse_mass[static_cast<std::size_t>(b)] * f[static_cast<std::size_t>(b)];
  std::vector<double> un(static_cast<std::size_t>(full.contacts));
  for (int c = 0; c < full.contacts; ++c) {
    double u = full.q(3 * c);
    for (int i = 0; i < 2; ++i) {
      const int b = F.body[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)];
      if (b >= 0) u += F.jacobian[static_cast<std::size_t>(c)][static_cast<std::size_t>(i)].row(0).dot(f[static_cast<std::size_t>(b)]);
    }
    un[static_cast<std::size_t>(c)] = u;
  }
  return un;
}

}  // namespace

FrictionSolverOptions friction_solver_options(const WorldParams& params) {
  FrictionSolverOptions o;
  o.method = params.solver_method;
  o.tolerance = params.gs_tolerance;
  o.max_sweeps = params.gs_max_iterations;
  o.relaxation = params.gs_relaxation;
  o.order = params.gs_order;
  o.threads = std::max(1, params.threads);   // used by SweepOrder::kColoured only (same bits for any count)
  o.warm_start = true;   // r holds the remembered impulses (zero without warm start)
  o.warmup_tolerance = params.newton_warmup_tolerance;
  o.warmup_sweeps = params.newton_warmup_sweeps;
  o.max_newton_iterations = params.newton_max_iterations;
  o.body_inner = params.newton_inner;
  o.anderson_memory = params.newton_anderson_memory;
  return o;
}

void World::solve_contacts(StepStats& stats) {
  const FrictionSolverOptions o = friction_solver_options(params_);
  const int m = static_cast<int>(contacts_.size());
  stats.contacts = m;
  Eigen::VectorXd r0;
  warm_start_impulses(r0);

  // The points that enter the solve: those the free motion closes (q_N <= 0) and those that carried an
  // impulse last step. The others carry none (r = 0) as long as their end-of-step normal velocity
  // u_N = J v + q_N stays >= 0 under the impulses found, which is checked after the solve; a point that
  // fails the check joins and the problem is solved again (warm). The answer is thus a solution of the
  // problem of all points. Why: a candidate whose gap does not close adds its e = g / (theta dt) to q, and
  // Siconos' error divides by |q| (friction_contact.h), so the far candidates of the contact margin would
  // make any tolerance meaningless (measured on a 50-grain bed: |q| = 225 m/s with them, 0.035 without).
  // "Closes" is taken with a margin: a point whose free motion opens it more slowly than the fastest
  // closing point (v_close) may well be closed by the impulses (grains at rest on each other: the same free
  // fall, zero relative free velocity, a gap of rounding size), so it enters too (selection_margin; on the
  // 50-grain bench bed without it, Gauss-Seidel capped at 200 sweeps ran 5-8 rounds a step).
  double v_close = 0.0;
  for (int c = 0; c < m; ++c) v_close = std::max(v_close, -full_.q(3 * c));
  std::vector<int> rows;
  std::vector<char> in(static_cast<std::size_t>(m), 0);
  for (int c = 0; c < m; ++c)
    if (full_.q(3 * c) <= params_.selection_margin * v_close || r0.segment<3>(3 * c).squaredNorm() > 0.0) {
      rows.push_back(c);
      in[static_cast<std::size_t>(c)] = 1;
    }
  Eigen::VectorXd r, u, r_all = r0;
  FrictionSolverResult res;
  res.status = FrictionSolveStatus::kConverged;
  for (int round = 0; m > 0; ++round) {
    extract_rows(full_, rows, problem_);
    r.resize(3 * static_cast<Eigen::Index>(rows.size()));
    for (std::size_t k = 0; k < rows.size(); ++k) r.segment<3>(3 * static_cast<Eigen::Index>(k)) = r_all.segment<3>(3 * rows[k]);
    if (solve_observer_ && !rows.empty()) solve_observer_(problem_, r, o);
    const FrictionSolverResult sub = rows.empty() ? FrictionSolverResult{} : solve_friction_contact(problem_, o, r, u);
    if (!rows.empty()) {
      res = sub;
      stats.iterations += sub.sweeps;
      stats.newton_iterations += sub.newton_iterations;
      stats.line_search_failures += sub.line_search_failures;
    }
    ++stats.solve_rounds;
    if (res.status == FrictionSolveStatus::kInvalidInput || r.size() != 3 * static_cast<Eigen::Index>(rows.size())) break;
    r_all.setZero();
    for (std::size_t k = 0; k < rows.size(); ++k) r_all.segment<3>(3 * rows[k]) = r.segment<3>(3 * static_cast<Eigen::Index>(k));
    const std::vector<double> un = normal_velocities(full_, rows, r);
    int joined = 0;
    for (int c = 0; c < m; ++c)
      if (!in[static_cast<std::size_t>(c)] && un[static_cast<std::size_t>(c)] < 0.0) {
        in[static_cast<std::size_t>(c)] = 1;
        ++joined;
      }
    if (joined == 0) break;
    rows.clear();
    for (int c = 0; c < m; ++c)
      if (in[static_cast<std::size_t>(c)]) rows.push_back(c);
  }
  stats.solved_contacts = static_cast<int>(rows.size());
  stats.solver_status = res.status;
  stats.residual = res.error;
  if (res.status != FrictionSolveStatus::kConverged) stats.status = StepStatus::kNotConverged;
  if (res.status == FrictionSolveStatus::kInvalidInput) {
    stats.status = StepStatus::kSolverFailed;
    r_all.setZero();
  }
  for (int k = 0; k < m; ++k) {
    Contact& c = contacts_[static_cast<std::size_t>(k)];
    c.impulse = r_all.segment<3>(3 * k);
    if (c.impulse.squaredNorm() > 0.0) apply_impulse(c, c.impulse);
  }
  // Plate forces and active count.
  const double dt = params_.dt;
  for (const Contact& c : contacts_) {
    if (c.impulse.x() > 0.0) ++stats.active_contacts;
    const Vec3 p = c.impulse_world();
    if (c.a == kTopPlate) stats.top_force += -p.z() / dt;
    if (c.a == kBottomPlate) stats.bottom_force += p.z() / dt;
  }
}

bool World::integrate(const StepStart& s0, StepStats& stats) {
  const double dt = params_.dt, theta = params_.theta;
  const std::size_t n = bodies_.size();
  // Check the state before committing positions.
  for (const Body& b : bodies_)
    if (!b.velocity.allFinite() || !b.angular_velocity.allFinite()) {
      stats.status = StepStatus::kNonFiniteState;
      for (std::size_t i = 0; i < n; ++i) {
        bodies_[i].velocity = s0.v[i];
        bodies_[i].angular_velocity = s0.w[i];
      }
      top_v_ = s0.top_v;
      return false;
    }
  // Positions (theta-method).
  for (std::size_t i = 0; i < n; ++i) {
    Body& b = bodies_[i];
    const Vec3 v = (1.0 - theta) * s0.v[i] + theta * b.velocity;
    const Vec3 w = (1.0 - theta) * s0.w[i] + theta * b.angular_velocity;
    b.pose.translation += dt * v;
    b.pose.rotation = integrate_rotation(b.pose.rotation, w, dt);
  }
  if (servo()) {
    top_z_ += dt * top_v_;  // implicit Euler, consistent with the spring's implicit velocity update
  } else if (walls_.top_mode == TopPlateMode::kDisplacement || walls_.top_mode == TopPlateMode::kForce) {
    top_z_ += dt * ((1.0 - theta) * s0.top_v + theta * top_v_);
  }
  if (walls_.top_mode == TopPlateMode::kDisplacement) top_target_z_ -= dt * walls_.top_rate;
  return true;
}

void World::remember_impulses(const StepStart& s0) {
  // Each point in b's body frame (start-of-step pose: a material point of b keeps its body coordinates, so
  // the next step matches by proximity).
  remembered_.clear();
  remembered_dt_ = params_.dt;
  if (!params_.warm_start) return;
  for (const Contact& c : contacts_)
    if (c.impulse.squaredNorm() > 0.0)
      remembered_[{c.id_a, c.id_b}].push_back(
          {s0.pose[static_cast<std::size_t>(c.b)].apply_inverse(c.point), c.impulse_world(), false});
}

StepStats World::step() {
  StepStats stats;
  const StepStart s0 = start_of_step();
  detect_contacts(stats);
  gap_biases();        // from the start-of-step normal velocities, before the free motion
  free_velocities();
  assemble_problem();
  solve_contacts(stats);
  if (!integrate(s0, stats)) return stats;
  remember_impulses(s0);
  time_ += params_.dt;
  ++steps_;
  return stats;
}

FrictionContactProblem World::last_problem() const {
  // The body form as solved (the points that entered the solve, solve_contacts), with its block-sparse W
  // (for FCLIB files and for solvers that need W).
  FrictionContactProblem p = problem_;
  p.W_blocks = to_block_sparse(p.body_form, p.contacts);
  return p;
}

}  // namespace crush
