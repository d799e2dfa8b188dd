#include "solver/dynamics/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crush {

const char* to_string(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kNotConverged: return "not_converged";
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

// Velocity change at lever arm r of a body with inverse mass im and world inverse inertia ii per unit
// impulse: (im I - [r]x ii [r]x).
Mat3 point_compliance(double im, const Mat3& ii, const Vec3& r) {
  const Mat3 s = skew(r);
  return im * Mat3::Identity() - s * ii * s;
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
  drop_contacts_of(index);
  first.id = next_id_++;
  bodies_[static_cast<std::size_t>(index)] = std::move(first);
  broad_phase_.reset();
  return add_body(std::move(second));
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

StepStats World::step() {
  StepStats stats;
  const double dt = params_.dt, theta = params_.theta;
  const int n = static_cast<int>(bodies_.size());

  // Start-of-step velocities (for the theta position update and the gap prediction).
  std::vector<Vec3> v0(static_cast<std::size_t>(n)), w0(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    v0[static_cast<std::size_t>(i)] = bodies_[static_cast<std::size_t>(i)].velocity;
    w0[static_cast<std::size_t>(i)] = bodies_[static_cast<std::size_t>(i)].angular_velocity;
  }
  const double top_v0 = top_v_;
  std::vector<Pose> pose0(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) pose0[static_cast<std::size_t>(i)] = bodies_[static_cast<std::size_t>(i)].pose;

  detect_contacts(stats);

  // Gap bias from the start-of-step normal velocities, before the free motion.
  inv_inertia_world_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) inv_inertia_world_[static_cast<std::size_t>(i)] = bodies_[static_cast<std::size_t>(i)].inverse_inertia_world();
  for (Contact& c : contacts_) {
    const double un0 = relative_velocity_local(c).x();
    const double predicted = c.gap + dt * (1.0 - theta) * un0;
    c.bias = predicted > 0.0 ? predicted / (theta * dt) : params_.overlap_recovery * predicted / (theta * dt);
  }

  // Free velocities.
  const double t_theta = time_ + theta * dt;
  for (Body& b : bodies_) {
    b.velocity += dt * params_.gravity;
    const Mat3 iw = b.inertia_world();
    const Vec3 gyro = -b.angular_velocity.cross(iw * b.angular_velocity);
    b.angular_velocity += dt * (b.inverse_inertia_world() * gyro);
  }
  const bool servo = walls_.top_mode == TopPlateMode::kDisplacement && walls_.top_stiffness > 0.0;
  if (walls_.top_mode == TopPlateMode::kForce) {
    top_v_ += dt * (params_.gravity.z() - top_load(t_theta) / walls_.top_mass);
  } else if (servo) {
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

  // Delassus blocks and warm start.
  for (Contact& c : contacts_) {
    const Body& b = bodies_[static_cast<std::size_t>(c.b)];
    Mat3 w = point_compliance(1.0 / b.mass, inv_inertia_world_[static_cast<std::size_t>(c.b)], c.r_b);
    if (!is_wall(c.a)) {
      const Body& a = bodies_[static_cast<std::size_t>(c.a)];
      w += point_compliance(1.0 / a.mass, inv_inertia_world_[static_cast<std::size_t>(c.a)], c.r_a);
    } else if (c.a == kTopPlate) {
      w += Vec3::UnitZ() * Vec3::UnitZ().transpose() * top_inverse_mass();
    }
    Mat3 local = c.frame.transpose() * w * c.frame;
    local = 0.5 * (local + local.transpose()).eval();
    prepare_local_coulomb(local, c.mu, c.block);
    c.impulse = Vec3::Zero();
    if (params_.warm_start) {
      // The nearest remembered point of the same pair within 0.1 d, each remembered point used once
      // (a manifold that gained a point must not count an old impulse twice).
      const auto it = remembered_.find({c.id_a, c.id_b});
      if (it != remembered_.end()) {
        const Vec3 pb = b.pose.apply_inverse(c.point);
        double best = 0.1 * b.diameter;
        best *= best;
        Remembered* pick = nullptr;
        for (Remembered& m : it->second) {
          if (m.used) continue;
          const double d2 = (m.point_in_b - pb).squaredNorm();
          if (d2 < best) {
            best = d2;
            pick = &m;
          }
        }
        if (pick) {
          pick->used = true;
          // An impulse is a force times dt: when the step changed (deposition -> loading), rescale.
          const double scale = remembered_dt_ > 0.0 && remembered_dt_ != dt ? dt / remembered_dt_ : 1.0;
          c.impulse = project_on_coulomb_cone(c.frame.transpose() * (scale * pick->impulse_world), c.mu);
        }
      }
    }
    if (c.impulse.squaredNorm() > 0.0) apply_impulse(c, c.impulse);
  }

  // Nonlinear Gauss-Seidel. Convergence: the friction-contact residual, not the impulse change (with
  // redundant contacts, e.g. the 4 corners of a face on a face, W is singular and the impulses may
  // wander along its null space while the velocities are already right). Per contact
  //   res_c = | r - P_K(r - u_hat / W_NN) |,  u_hat = u + e e_N + mu |u_T| e_N  (De Saxce),
  // which is zero exactly at a solution and has the units of an impulse; the step converges when
  // sqrt(sum res_c^2) <= gs_tolerance * sqrt(sum |r_c|^2) (or when every res_c is zero). Checked every
  // kResidualEvery sweeps, as it costs about a sweep.
  constexpr int kResidualEvery = 2;
  stats.status = StepStatus::kOk;
  stats.contacts = static_cast<int>(contacts_.size());
  int iter = 0;
  double residual = 0.0;
  bool converged = contacts_.empty();
  const std::size_t nc = contacts_.size();
  while (!converged && iter < params_.gs_max_iterations) {
    ++iter;
    // Symmetric Gauss-Seidel: forward and backward sweeps alternate, which propagates load through
    // chains (stacks, force chains) in both directions.
    const bool forward = iter % 2 == 1;
    for (std::size_t k = 0; k < nc; ++k) {
      Contact& c = contacts_[forward ? k : nc - 1 - k];
      if (!c.block.valid) continue;
      Vec3 u = relative_velocity_local(c);
      u.x() += c.bias;
      const Vec3 b = u - c.block.W * c.impulse;
      Vec3 r = c.impulse;
      // The previous sweep's slide root starts Newton (2-4 evaluations instead of ~10 from the
      // stiffness scale); the root itself is found to the same few ulps either way.
      solve_local_coulomb(c.block, b, r, nullptr, &c.sigma_hint);
      if (params_.gs_relaxation != 1.0)
        r = project_on_coulomb_cone(c.impulse + params_.gs_relaxation * (r - c.impulse), c.mu);
      const Vec3 dr = r - c.impulse;
      if (dr.squaredNorm() > 0.0) apply_impulse(c, dr);
      c.impulse = r;
    }
    if (iter % kResidualEvery == 0 || iter == params_.gs_max_iterations) {
      double res2 = 0.0, r2 = 0.0;
      for (const Contact& c : contacts_) {
        if (!c.block.valid) continue;
        Vec3 u = relative_velocity_local(c);
        u.x() += c.bias + c.mu * std::hypot(u.y(), u.z());
        const Vec3 d = c.impulse - project_on_coulomb_cone(c.impulse - u / c.block.W(0, 0), c.mu);
        res2 += d.squaredNorm();
        r2 += c.impulse.squaredNorm();
      }
      residual = r2 > 0.0 ? std::sqrt(res2 / r2) : std::sqrt(res2);
      converged = res2 == 0.0 || residual <= params_.gs_tolerance;
    }
  }
  stats.iterations = iter;
  stats.residual = residual;
  if (!converged) stats.status = StepStatus::kNotConverged;

  // Plate forces and active count.
  for (const Contact& c : contacts_) {
    if (c.impulse.x() > 0.0) ++stats.active_contacts;
    const Vec3 p = c.impulse_world();
    if (c.a == kTopPlate) stats.top_force += -p.z() / dt;
    if (c.a == kBottomPlate) stats.bottom_force += p.z() / dt;
  }

  // Check the state before committing positions.
  for (const Body& b : bodies_)
    if (!b.velocity.allFinite() || !b.angular_velocity.allFinite()) {
      stats.status = StepStatus::kNonFiniteState;
      for (int i = 0; i < n; ++i) {
        bodies_[static_cast<std::size_t>(i)].velocity = v0[static_cast<std::size_t>(i)];
        bodies_[static_cast<std::size_t>(i)].angular_velocity = w0[static_cast<std::size_t>(i)];
      }
      top_v_ = top_v0;
      return stats;
    }

  // Positions (theta-method).
  for (int i = 0; i < n; ++i) {
    Body& b = bodies_[static_cast<std::size_t>(i)];
    const Vec3 v = (1.0 - theta) * v0[static_cast<std::size_t>(i)] + theta * b.velocity;
    const Vec3 w = (1.0 - theta) * w0[static_cast<std::size_t>(i)] + theta * b.angular_velocity;
    b.pose.translation += dt * v;
    b.pose.rotation = integrate_rotation(b.pose.rotation, w, dt);
  }
  if (servo) {
    top_z_ += dt * top_v_;  // implicit Euler, consistent with the spring's implicit velocity update
  } else if (walls_.top_mode == TopPlateMode::kDisplacement || walls_.top_mode == TopPlateMode::kForce) {
    top_z_ += dt * ((1.0 - theta) * top_v0 + theta * top_v_);
  }
  if (walls_.top_mode == TopPlateMode::kDisplacement) top_target_z_ -= dt * walls_.top_rate;

  // Remember impulses for the next step's warm start, each point in b's body frame (start-of-step
  // pose: a material point of b keeps its body coordinates, so the next step matches by proximity).
  remembered_.clear();
  remembered_dt_ = dt;
  if (params_.warm_start)
    for (const Contact& c : contacts_)
      if (c.impulse.squaredNorm() > 0.0)
        remembered_[{c.id_a, c.id_b}].push_back(
            {pose0[static_cast<std::size_t>(c.b)].apply_inverse(c.point), c.impulse_world(), false});

  time_ += dt;
  ++steps_;
  return stats;
}

FrictionContactProblem World::last_problem() const {
  // u = W r + q with q the relative velocity without impulses (free velocity plus the gap bias).
  FrictionContactProblem p;
  const int m = static_cast<int>(contacts_.size());
  p.contacts = m;
  p.W_dense = Eigen::MatrixXd::Zero(3 * m, 3 * m);
  p.q = Eigen::VectorXd::Zero(3 * m);
  p.mu.resize(static_cast<std::size_t>(m));
  // Jacobian rows per contact as 3 x 6 blocks per body: u = C^T (v_b + w_b x r_b - v_a - w_a x r_a).
  // Coupling of two contacts through a shared body: (1/m) I - [r_c]x I^-1 [r_d]x.
  auto compliance = [&](int body, const Vec3& r_c, const Vec3& r_d) {
    const Body& bb = bodies_[static_cast<std::size_t>(body)];
    const Mat3& ii = inv_inertia_world_[static_cast<std::size_t>(body)];  // the step's, as the solve used
    return Mat3((1.0 / bb.mass) * Mat3::Identity() - skew(r_c) * ii * skew(r_d));
  };
  for (int i = 0; i < m; ++i) {
    const Contact& ci = contacts_[static_cast<std::size_t>(i)];
    p.mu[static_cast<std::size_t>(i)] = ci.mu;
    for (int j = 0; j < m; ++j) {
      const Contact& cj = contacts_[static_cast<std::size_t>(j)];
      Mat3 w = Mat3::Zero();
      // sign +1 when the shared body is b in both or a in both.
      auto add = [&](int bi, const Vec3& ri, double si, int bj, const Vec3& rj, double sj) {
        if (is_wall(bi) || bi != bj) return;
        w += si * sj * compliance(bi, ri, rj);
      };
      add(ci.b, ci.r_b, 1.0, cj.b, cj.r_b, 1.0);
      add(ci.b, ci.r_b, 1.0, cj.a, cj.r_a, -1.0);
      add(ci.a, ci.r_a, -1.0, cj.b, cj.r_b, 1.0);
      add(ci.a, ci.r_a, -1.0, cj.a, cj.r_a, -1.0);
      if (ci.a == kTopPlate && cj.a == kTopPlate) w += Vec3::UnitZ() * Vec3::UnitZ().transpose() * top_inverse_mass();
      p.W_dense.block<3, 3>(3 * i, 3 * j) = ci.frame.transpose() * w * cj.frame;
    }
  }
  // q = u(end) - W r, from the final velocities and impulses.
  Eigen::VectorXd r(3 * m);
  for (int i = 0; i < m; ++i) {
    const Contact& c = contacts_[static_cast<std::size_t>(i)];
    r.segment<3>(3 * i) = c.impulse;
  }
  Eigen::VectorXd u(3 * m);
  for (int i = 0; i < m; ++i) {
    const Contact& c = contacts_[static_cast<std::size_t>(i)];
    // The bodies' velocities are the end-of-step ones; the stored lever arms are the step's.
    Vec3 ul = relative_velocity_local(c);
    ul.x() += c.bias;
    u.segment<3>(3 * i) = ul;
  }
  p.q = u - p.W_dense * r;
  p.W_blocks = to_block_sparse(p.W_dense);
  return p;
}

}  // namespace crush
