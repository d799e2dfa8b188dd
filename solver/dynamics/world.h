// The NSCD world: rigid polyhedral grains in a cylindrical container between two plates, advanced by
// the Moreau-Jean theta-method at the velocity level, with contact impulses from the friction-contact
// problem of all contact points (Signorini + Coulomb, exact: no penalty, no regularisation, no
// restitution), solved by solve_friction_contact (friction_solver.h), the same code that `crushbench
// fclib-solve` and the FCLIB benchmarks run.
//
// One step (t -> t + dt), each stage a function of World:
//  1. detect_contacts: contacts at the start-of-step configuration: broad phase on margin-inflated boxes,
//     the common plane for grain pairs, plane and cylinder contacts for the walls. Every contact point
//     within the margin enters the problem, with its gap g.
//  2. gap_biases: Signorini on the end-of-step gap. With the theta position update, the predicted gap is
//     g + dt ((1 - theta) u_n^k + theta u_n^{k+1}); requiring it non-negative where it would close gives,
//     per point, the velocity-level condition  u_n^{k+1} + e >= 0  _|_  r_n >= 0  with
//     e = max(g + dt (1 - theta) u_n^k, 0) / (theta dt). A point whose gap does not close this step
//     thus carries no impulse: "a contact enters the problem where its predicted gap closes". Existing
//     overlap (e = 0 for g < 0) is held, not pushed out (no energy from penetration), unless
//     overlap_recovery > 0 asks for a fraction of it back per step.
//  3. free_velocities: v_free = v + dt g, omega_free = omega - dt I^-1 (omega x I omega) (explicit
//     gyroscopic); the force-controlled top plate: v_free = v + dt (g - F(t_theta) / m_plate); the servo
//     plate its implicit spring-damper update.
//  4. assemble_problem: the body form of the problem (friction_contact.h): per grain its 6x6 inverse
//     mass, per point its frame C and lever arms, J = C^T [I, -[r]x] (with the sign of its side), q the
//     free relative velocity plus e e_N; a plate that moves under the impulses is one more body.
//  5. solve_contacts: solve_friction_contact with the world's method (Gauss-Seidel, or Gauss-Seidel then
//     proximal Newton), warm-started from the last step's impulses; stops at gs_tolerance on Siconos'
//     error measure, or at a cap, with the solver's status recorded in StepStats (never silently). The
//     impulses are applied to the bodies.
//  6. integrate: positions x += dt ((1 - theta) v^k + theta v^{k+1}); orientations by the exact exponential
//     map of the same mix of angular velocities.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "solver/common/types.h"
#include "solver/contact/broad_phase.h"
#include "solver/contact/common_plane.h"
#include "solver/contact/contact_types.h"
#include "solver/contact/wall_contact.h"
#include "solver/dynamics/body.h"
#include "solver/dynamics/friction_contact.h"
#include "solver/dynamics/friction_solver.h"
#include "solver/dynamics/local_coulomb.h"

namespace crush {

// Walls are addressed by negative "body indices" in contacts.
inline constexpr int kBottomPlate = -1;
inline constexpr int kTopPlate = -2;
inline constexpr int kCylinder = -3;
inline bool is_wall(int index) { return index < 0; }

enum class TopPlateMode : std::uint8_t {
  kOff = 0,        // no top plate
  kFixed,          // fixed at z
  kDisplacement,   // displacement control: the target z*(t) = z0 - rate t; see WallParams::top_stiffness
  kForce,          // dynamic along z with its own mass under gravity and the load F(t) = F0 + F_dot t (downward)
};

// The fields a scene sets (solver/scene/scene_mapping.h, the one place) have no physical default here:
// doubles start at kUnset (NaN), flags and counts at "off".
struct WallParams {
  bool bottom_plate = false;
  double bottom_z = 0.0;
  bool cylinder = false;
  double cylinder_radius = kUnset;
  Vec3 cylinder_axis_point = Vec3::Zero();
  TopPlateMode top_mode = TopPlateMode::kOff;
  double top_z = 1.0;          // initial height
  double top_rate = 0.0;       // kDisplacement: downward speed of the target (> 0 moves down)
  // kDisplacement: the plate follows its target through the loading machine's stiffness k (N/m) with
  // critical damping, F = k (z* - z) - c (v - v*), integrated implicitly. k <= 0 makes the plate purely
  // kinematic (z = z*). Why a stiffness: the grains are rigid, so a kinematic plate pressing a jammed
  // chain of grains against the bottom plate makes the contact problem infeasible (no finite impulse
  // keeps both Signorini conditions): the force would be whatever the Gauss-Seidel iteration cap gives.
  // A real load frame is compliant; with k the force ramps at k * rate once the grains are jammed.
  double top_stiffness = 0.0;
  double top_damping_ratio = 1.0;
  double top_mass = kUnset;    // kForce and servo kDisplacement: plate mass
  double top_force_rate = 0.0; // kForce: F_dot (downward force per unit time)
  double top_force_offset = 0.0;
  double friction_plate = kUnset;     // grain-plate friction (the paper: the particle friction)
  double friction_cylinder = kUnset;  // the paper: 0
};

// As WallParams: what the scene sets starts unset here.
struct WorldParams {
  double dt = kUnset;
  // Moreau-Jean theta in [0.5, 1]; the scene's default is 1: with theta < 1 the position update carries
  // (1 - theta) of the start-of-step velocity, so an impact penetrates by (1 - theta) dt |u_n| before the
  // contact holds.
  double theta = kUnset;
  Vec3 gravity = Vec3::Constant(kUnset);
  double friction = kUnset;              // grain-grain Coulomb coefficient
  // A contact point enters the problem when its gap is below this fraction of the smaller body's
  // diameter (it then carries impulse only if its predicted gap closes). Unit: fraction of d.
  double contact_margin = kUnset;
  double overlap_recovery = kUnset;      // fraction of an existing overlap removed per step (0 = hold)
  double gs_tolerance = kUnset;          // the contact solve's tolerance on fc3d_error (friction_contact.h)
  int gs_max_iterations = 0;             // Gauss-Seidel sweep cap (the method's, or the warm-up's)
  // Over-relaxation of each local update, r <- P_K(r_old + omega (r_exact - r_old)); 1 = plain Gauss-Seidel.
  double gs_relaxation = 1.0;
  bool brute_force_pairs = false;        // all pairs instead of a broad phase (for a handful of bodies)
  bool warm_start = false;               // impulses of persistent contacts from the last step
  int threads = 1;                       // OpenMP threads: contact detection, kColoured sweeps (results identical)
  CommonPlaneOptions narrow_phase{};
  // The contact solve (solver/dynamics/friction_solver.h): method, sweep order, and the Newton method's
  // warm-up and cap (set by the scene: solver.method, solver.gs_order, solver.newton_*).
  FrictionMethod solver_method = FrictionMethod::kGaussSeidel;
  SweepOrder gs_order = SweepOrder::kForward;
  double newton_warmup_tolerance = kUnset;
  int newton_warmup_sweeps = 0;
  int newton_max_iterations = 0;
  BodyInnerSolver newton_inner = BodyInnerSolver::kHybrid;
  int newton_anderson_memory = 0;
  // A point enters the solve when its free normal velocity q_N is at most this fraction of the fastest
  // closing speed of the step (see World::solve_contacts); 0 takes only the points the free motion closes
  // (more join rounds). Unit: fraction of max(-q_N). Not a scene key: a property of the solve, not of
  // the physics (the answer solves the problem of all points either way).
  double selection_margin = 1.0;
};

enum class StepStatus : std::uint8_t {
  kOk = 0,
  kNotConverged,     // the contact solve stopped before its tolerance (solver_status says why); step taken
  kNonFiniteState,   // NaN/inf in a velocity or position: the step was not taken
  kContactFailed,    // the narrow phase returned a failure status for some pair (counted in stats)
  kSolverFailed,     // the contact problem was rejected (invalid input): no impulses this step
};
const char* to_string(StepStatus s);

struct StepStats {
  StepStatus status = StepStatus::kOk;
  FrictionSolveStatus solver_status = FrictionSolveStatus::kConverged;
  int iterations = 0;          // Gauss-Seidel sweeps
  int newton_iterations = 0;   // Newton iterations (linear solves) of FrictionMethod::kProxNewton
  int line_search_failures = 0;
  double residual = 0.0;       // fc3d_error of the returned impulses (friction_contact.h)
  int contacts = 0;            // contact points within the margin
  int solved_contacts = 0;     // of those, the points that entered the solve (see World::solve_contacts)
  int solve_rounds = 0;        // solves of the step (a point that had to join makes one more)
  int active_contacts = 0;     // points with a non-zero normal impulse
  int candidate_pairs = 0;     // broad-phase pairs
  int contact_failures = 0;    // narrow-phase failures (pairs skipped)
  double top_force = 0.0;      // force of the grains on the top plate along -z (compression positive)
  double bottom_force = 0.0;   // force of the grains on the bottom plate along -z
};

// One contact point of the last step, for observers (stress, coordination, force networks).
struct Contact {
  int a = 0, b = 0;            // body indices (a may be a wall: kBottomPlate, kTopPlate, kCylinder)
  std::int64_t id_a = 0, id_b = 0;
  Vec3 point = Vec3::Zero();   // world
  Mat3 frame = Mat3::Identity();  // columns n (from a to b), t1, t2
  double gap = 0.0;
  double mu = 0.0;
  Vec3 impulse = Vec3::Zero(); // local [N, T1, T2], on b (a receives the opposite)
  Vec3 r_a = Vec3::Zero(), r_b = Vec3::Zero();  // lever arms from the centroids (zero for walls)
  double bias = 0.0;           // e of the Signorini condition
  Vec3 impulse_world() const { return frame * impulse; }
  Vec3 normal() const { return frame.col(0); }
};

// The options World::solve_contacts solves with, from its parameters (method, tolerance, caps, warm-up, inner
// solver, Anderson memory; warm start on: r holds the remembered impulses).
FrictionSolverOptions friction_solver_options(const WorldParams& params);

class World {
 public:
  explicit World(const WorldParams& params = {}, const WallParams& walls = {});

  // Adds a grain; returns its index. The id is assigned by the world.
  int add_body(Body body);
  // Removes body i (order of the others kept); its contacts' warm starts are dropped. Its contacts leave
  // contacts() and the others' body indices above i shift down, so contacts() stays consistent with bodies().
  void remove_body(int index);
  // Replaces body i by `first` (keeping index i) and appends `second`; new ids for both. The old body's
  // contacts leave contacts() (the new ones are found at the next step's detection).
  int replace_with_pair(int index, Body first, Body second);
  // Replaces body i by children[0] (keeping index i) and appends the others in order; new ids in that
  // order (for two children the same as replace_with_pair). Returns the children's indices. `children`
  // must not be empty.
  std::vector<int> replace_with(int index, std::vector<Body> children);

  StepStats step();

  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  const std::vector<Body>& bodies() const { return bodies_; }
  std::vector<Body>& mutable_bodies() { return bodies_; }
  // The contacts of the last step, with its impulses; after remove_body / replace_with_pair only those
  // between bodies that are still there (indices and ids always match bodies()).
  const std::vector<Contact>& contacts() const { return contacts_; }
  const WorldParams& params() const { return params_; }
  WorldParams& mutable_params() { return params_; }
  const WallParams& walls() const { return walls_; }
  WallParams& mutable_walls() { return walls_; }
  // Puts the top plate at height z in the given mode (the scene does this when loading starts).
  void set_top_plate(TopPlateMode mode, double z) {
    walls_.top_mode = mode;
    top_z_ = z;
    top_target_z_ = z;
    top_v_ = mode == TopPlateMode::kDisplacement ? -walls_.top_rate : 0.0;
  }
  double top_target_z() const { return top_target_z_; }
  double top_z() const { return top_z_; }
  double top_velocity() const { return top_v_; }
  double kinetic_energy() const;
  // The load on the top plate at time t (kForce mode), downward.
  double top_load(double t) const { return walls_.top_force_offset + walls_.top_force_rate * t; }

  // The friction-contact problem of the last step as it was solved (body form, q, mu), with its W also
  // block-sparse (for export to FCLIB and for cross-checks against Siconos).
  FrictionContactProblem last_problem() const;

  // Whole state for checkpoints: time, steps, plate, bodies (ids, poses, velocities), next id.
  struct State {
    double time = 0.0;
    std::int64_t steps = 0;
    double top_z = 0.0, top_v = 0.0, top_target_z = 0.0;
    std::int64_t next_id = 0;
  };
  State state() const { return {time_, steps_, top_z_, top_v_, top_target_z_, next_id_}; }
  // Clears the warm-start memory (impulses and common-plane caches); restore_warm_start puts it back.
  void restore(const State& s, std::vector<Body> bodies);

  // What the next step's warm start reads: the last step's impulses per pair (with the points in b's body
  // frame) and the common-plane caches per pair, in key order. Saved with a checkpoint, so that a resumed
  // run with warm start on continues bit for bit.
  struct WarmStartState {
    struct Impulse {
      std::int64_t id_a = 0, id_b = 0;
      Vec3 point_in_b = Vec3::Zero();
      Vec3 impulse_world = Vec3::Zero();
    };
    struct Plane {
      std::int64_t id_a = 0, id_b = 0;
      CommonPlaneCache cache;
    };
    std::vector<Impulse> impulses;
    std::vector<Plane> planes;
    double dt = 0.0;   // the step the impulses were computed with (rescaled to the next step's dt)
  };
  WarmStartState warm_start_state() const;
  void restore_warm_start(const WarmStartState& w);

  // Called before each solve of solve_contacts (one per round) with the problem, the warm start r and the
  // options it is then solved with: for paired comparisons of solver settings on a run's own sequence of
  // problems (crushbench solve-replay). It cannot change the step (it gets const references).
  using SolveObserver =
      std::function<void(const FrictionContactProblem&, const Eigen::VectorXd&, const FrictionSolverOptions&)>;
  void set_solve_observer(SolveObserver observer) { solve_observer_ = std::move(observer); }

 private:
  // The stages of step(), in order.
  struct StepStart {
    std::vector<Vec3> v, w;
    std::vector<Pose> pose;
    double top_v = 0.0;
  };
  StepStart start_of_step() const;
  void detect_contacts(StepStats& stats);      // contacts at the start-of-step configuration
  void gap_biases();                           // Signorini's e per point, from the start-of-step velocities
  void free_velocities();                      // gravity, gyroscopic term, the plate's load or servo
  void assemble_problem();                     // full_: body form, q from the free velocities, mu
  void warm_start_impulses(Eigen::VectorXd& r0);
  void solve_contacts(StepStats& stats);       // solve_friction_contact, impulses applied to the bodies
  bool integrate(const StepStart& s0, StepStats& stats);   // positions; false on a non-finite state
  void remember_impulses(const StepStart& s0);
  bool servo() const { return walls_.top_mode == TopPlateMode::kDisplacement && walls_.top_stiffness > 0.0; }
  void drop_contacts_of(int index);
  void apply_impulse(const Contact& c, const Vec3& delta_local);
  Vec3 relative_velocity_local(const Contact& c) const;
  // Inverse of the top plate's (effective) mass in contact problems: 0 when kinematic or fixed.
  double top_inverse_mass() const;

  WorldParams params_;
  WallParams walls_;
  std::vector<Body> bodies_;
  std::vector<Contact> contacts_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  std::int64_t next_id_ = 0;
  double top_z_ = 1.0;
  double top_v_ = 0.0;
  double top_target_z_ = 1.0;
  SweepAndPrune broad_phase_;
  std::map<std::pair<std::int64_t, std::int64_t>, CommonPlaneCache> plane_cache_;
  // Warm start: last step's impulses per pair, with the contact point in b's body frame.
  struct Remembered {
    Vec3 point_in_b;
    Vec3 impulse_world;
    bool used;
  };
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<Remembered>> remembered_;
  double remembered_dt_ = 0.0;   // dt of the step that filled remembered_
  // The step's world inverse inertia per body, and its friction-contact problem.
  std::vector<Mat3> inv_inertia_world_;
  FrictionContactProblem full_;      // every contact point of the step
  FrictionContactProblem problem_;   // the points that entered the solve (solve_contacts)
  SolveObserver solve_observer_;
};

}  // namespace crush
