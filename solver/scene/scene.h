// A scene as plain data with defaults: what a scene file (TOML, read in app/io) describes. Everything is
// in SI units (m, kg, s, N, Pa); the paper's Table I in SI is the default. The simulation units of the
// paper (l_c = 0.025 m, rho_c = 2500 kg/m^3, a_c = 9.8 m/s^2) are not used inside: the solver is
// unit-free and every tolerance in it is relative, so running in SI keeps outputs comparable with the
// paper's figures (kN, cm, MPa) without conversions.
//
// A scene turns on only what it uses: walls, breakage, snapshots and VTK output are off unless enabled,
// and a handful of bodies can use brute-force pairs instead of the broad phase.
//
// This struct is the one holder of the physical defaults: the solver's own parameter structs have none and
// take their values from solver/scene/scene_mapping.h. Each key's meaning, unit and accepted values are in
// the key table of app/io/scene_file.cpp (docs/scene_keys.md, `crushbench keys`); the comments below say
// only what that table cannot.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "solver/breakage/diameter_measure.h"
#include "solver/common/types.h"
#include "solver/dynamics/friction_solver.h"

namespace crush {

// The lever arm of a contact in a grain's stress Eq. (2) (solver/scene/grain_loads.h): the contact
// vector x_contact - x_centre, or the paper's "branch vector" taken literally (centre to centre; twice
// the contact vector at a wall). docs/model.md, "Lever arm".
enum class StressLever : std::uint8_t { kContact = 0, kBranch = 1 };

enum class Placement : std::uint8_t {
  kCentre = 0,   // one grain (or a column of grains) on the axis, resting orientation by deposition
  kRandom,       // grains at uniform random positions and orientations in the cylinder, without overlap
  kStack,        // grains stacked on the axis (verification: ten cubes)
  kExplicit,     // positions given in the scene (verification scenes)
};

enum class GrainShape : std::uint8_t {
  kRandomHull = 0,  // N vertices area-uniform on the ellipsoid (the paper)
  kCube,            // a cube of edge 2 * size_m (verification scenes)
  kBox,             // a box of half-extents half_axes * size_m
};

struct GrainSpec {
  GrainShape shape = GrainShape::kRandomHull;
  int vertices = 30;                         // points on the ellipsoid (the paper does not say; measured)
  Vec3 half_axes = Vec3(1.0, 0.9, 0.85);     // ellipsoid half-axes as multiples of size_m
  double size_m = 0.025;                     // generating radius r_p (m)
  double size_spread = 0.0;                  // relative uniform spread of size_m per grain (0 = none)
  double density = 2500.0;                   // kg/m^3
  int count = 1;
  Placement placement = Placement::kCentre;
  std::vector<Vec3> positions;               // kExplicit / overrides (m)
  Vec3 initial_velocity = Vec3::Zero();      // m/s, all grains
  bool random_orientation = true;
};

struct ContainerSpec {
  bool bottom_plate = true;
  bool cylinder = true;
  double cylinder_radius_m = 0.125;          // single grain 0.125, packed bed 0.175
  double friction_cylinder = 0.0;            // the paper: 0
  double friction_plate = -1.0;              // < 0: the particle friction
  Vec3 gravity = Vec3(0.0, 0.0, -9.8);       // m/s^2 (tilted for the incline scenes)
};

enum class LoadingMode : std::uint8_t { kNone = 0, kDisplacement, kForce };

struct LoadingSpec {
  LoadingMode mode = LoadingMode::kNone;
  double rate = 2.5e-4;          // kDisplacement: m/s downward; kForce: N/s (the paper: 1.2e3 N/s)
  // The top plate's mass: the dynamic plate of force control, and the servo of displacement control. For the
  // servo it is not a physical parameter, but Gauss-Seidel converges at a rate set by the mass ratio of the
  // plate and the grains it presses (a heavy plate on a light grain: ~100 sweeps per step; 0.01 kg: ~15).
  double plate_mass_kg = 0.01;
  // Displacement control: the loading machine's stiffness (N/m) between the prescribed displacement and
  // the plate (World: WallParams::top_stiffness explains why rigid grains need it). <= 0: kinematic plate.
  double machine_stiffness = 1e7;
  double h0_m = -1.0;            // top plate start height; <= 0: gap_m above the deposited grains' top
  double gap_m = 0.002;          // start gap above the deposit when h0 is not fixed
  double force_offset_N = 0.0;
};

struct TimeSpec {
  double dt = 5e-5;              // s (Table I)
  double theta = 1.0;            // Moreau-Jean theta in [0.5, 1] (see WorldParams::theta)
  double max_time = 1e9;         // s of simulated time (after deposition), a safety stop
  std::int64_t max_steps = 20000000;  // < 0: no limit; the default is a safety limit (README, "Run limits")
};

// The contact-solve method of the pour: the loading's (solver.method), or one of its own.
enum class DepositionMethod : std::uint8_t { kSolver = 0, kGaussSeidel, kProxNewton };

struct DepositionSpec {
  bool enabled = true;
  double max_time = 1.0;                   // s
  double kinetic_energy_per_grain = 1e-9;  // J: settled when the mean KE per grain is below this
  int settle_steps = 50;                   // consecutive steps below the threshold
  // The pour need not be as accurate as the loading: its own time step and Gauss-Seidel tolerance and
  // cap (0 = the loading values time.dt, solver.gs_tolerance, solver.gs_max_iterations). Why the loading
  // cannot be made that cheap: README, "Choices the paper leaves open" (the Gauss-Seidel entry).
  double dt = 0.0;
  double gs_tolerance = 0.0;
  int gs_max_iterations = 0;
  // The method of the pour (kSolver: solver.method). A pour by Gauss-Seidel and a loading by prox_newton give
  // the loading solves of several settings one and the same deposit.
  DepositionMethod method = DepositionMethod::kSolver;
};

struct BreakageSpec {
  bool enabled = false;
  std::string rule = "paper";
  double sigma_C = 20e6;        // Pa (Table I)
  double sigma_T = 10e6;        // Pa
  double sigma_S = 10e6;        // Pa (sigma_S = sigma_T: docs/model.md, "Failure criterion")
  double d0 = 0.05;             // m
  double weibull_m = 3.0;
  double pf = 0.6;
  double beta = 1.0;
  DiameterMeasure diameter = DiameterMeasure::kCircumscribed;  // d in the criterion's Weibull scaling
  StressLever lever = StressLever::kContact;              // l_c in the grain stress Eq. (2)
  double min_volume_m3 = 0.0;   // splits that would leave a part smaller are refused (named)
  int max_generation = -1;      // grains with more fractures are removed (packed bed: 10); < 0 none
  // Runaway guard: a split that would make more grains than this stops the run (kFragmentLimit, naming
  // the rule and the grain). The shipped scenes stay far below (the paper's bed: tens of thousands).
  int max_fragments = 200000;
  bool rigid_velocity_inheritance = false;  // false: both parts keep v and omega (the paper)
  // [breakage.params]: the rule's own parameters by name; those not set take the defaults the rule
  // declares in its own file (solver/breakage/rule_<name>.cpp), which also says their ranges.
  std::map<std::string, double> params;
};

struct StopSpec {
  double h_m = -1.0;            // stop when the plate height falls to h (single grain)
  double force_N = -1.0;        // stop when the top load reaches F (packed bed)
  bool first_break = false;     // stop at the first fracture (strength runs)
  double kinetic_energy_J = -1.0;  // stop when total KE falls below (deposit scenes), after min_time
  double min_time = 0.0;
};

struct OutputSpec {
  int timeseries_every = 100;          // steps between rows of timeseries.csv
  std::vector<double> snapshot_h_m;    // plate heights for fragments_/contacts_ snapshots
  std::vector<double> snapshot_force_N;
  int vtk_every = 0;                   // steps between ParaView frames (0 = off)
  int checkpoint_every = 0;            // steps between checkpoints (0 = off)
  bool export_fclib = false;           // write the friction-contact problem of selected steps
  std::vector<std::int64_t> export_fclib_steps;
};

struct SolverSpec {
  double friction = 0.3;         // particle friction mu (single grain 0.3, packed bed 0.4)
  // The contact solve (solver/dynamics/friction_solver.h): its method, its tolerance on Siconos' error
  // measure, the Gauss-Seidel sweep cap (of the method, or of the Newton method's warm-up) and order.
  FrictionMethod method = FrictionMethod::kGaussSeidel;
  double gs_tolerance = 1e-8;
  int gs_max_iterations = 2000;
  SweepOrder gs_order = SweepOrder::kSymmetric;
  // prox_newton: the Gauss-Seidel warm-up (to this error, at most this many sweeps), the cap on Newton
  // iterations per step, the inner solver of its proximal steps, and the memory of the Anderson
  // acceleration of its augmented Lagrangian steps (0: off; 5 by measurement, friction_solver.h). The cap of
  // 1000 by measurement (crushbench solve-replay, README "The contact solve"): on the CI bed's loading to its
  // first fracture, 6 seeds, it leaves 6 of 3058 solves unconverged at 1e-6 (200: 269; 3000: 3) for 16% more
  // CPU than 200.
  double newton_warmup_tolerance = 1e-4;
  int newton_warmup_sweeps = 50;
  int newton_max_iterations = 1000;
  BodyInnerSolver newton_inner = BodyInnerSolver::kHybrid;
  int newton_anderson_memory = 5;
  double contact_margin = 0.05;  // fraction of d
  bool brute_force_pairs = false;
  bool warm_start = true;
  int threads = 1;               // OpenMP threads: contact detection and gs_order = kColoured sweeps
  double overlap_recovery = 0.0;
};

struct Scene {
  std::string name = "scene";
  std::uint64_t seed = 1;
  GrainSpec grain;
  ContainerSpec container;
  LoadingSpec loading;
  TimeSpec time;
  DepositionSpec deposition;
  BreakageSpec breakage;
  StopSpec stop;
  OutputSpec output;
  SolverSpec solver;
};

}  // namespace crush
