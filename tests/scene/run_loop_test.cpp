// The run loop (solver/scene/run_loop.h): the row schedule of the pour and of the loading, snapshots by
// height and by plate load (also under displacement control), the order of the events, the stop
// sequence, and an interrupted loop continuing as if it had not stopped.
#include "solver/scene/run_loop.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/scene/verify_util.h"

namespace crush {
namespace {

// Two stacked cubes (2 cm) on the plate: a pour of ~15 steps (deposition.max_time), then the plate, 0.5 mm
// above them, moves down at 1 cm/s (1 um a step) through a loading machine of 1e7 N/m: it passes 0.4 mm and
// 0.2 mm above the cubes after ~100 and ~300 steps, touches after ~500, and the force then rises by ~10 N
// a step to the stop at 60 N.
Scene pressed_cubes() {
  Scene s = test::cube_scene(2, 0.01);
  s.deposition.enabled = true;
  s.deposition.max_time = 1.5e-3;
  s.time.dt = 1e-4;
  s.solver.gs_tolerance = 1e-10;
  s.loading.mode = LoadingMode::kDisplacement;
  s.loading.rate = 0.01;
  s.loading.gap_m = 5e-4;
  s.stop.force_N = 60.0;
  s.output.snapshot_h_m = {0.0402, 0.0404};
  s.output.snapshot_force_N = {45.0, 15.0};
  return s;
}

struct Event {
  std::string what;    // "row", "snapshot <tag>", "done", "stopped"
  std::int64_t step;   // world step
  Phase run_phase;
  std::int64_t loading_steps;
  double plate_load;
};

class Recorder final : public RunListener {
 public:
  void row_due(const Simulation& s, const SimulationStepInfo&) override { add("row", s); }
  void snapshot_crossed(const Simulation& s, const SnapshotMark& m) override { add("snapshot " + m.tag, s); }
  void step_done(const Simulation& s, const SimulationStepInfo&) override { add("done", s); }
  void stopped(const Simulation& s, const SimulationStepInfo&) override { add("stopped", s); }
  std::vector<Event> events;

 private:
  void add(const std::string& what, const Simulation& s) {
    events.push_back({what, s.world().step_count(), s.run_phase(), s.loading_steps(), s.plate_load()});
  }
};

std::vector<Event> only(const std::vector<Event>& ev, const std::string& prefix) {
  std::vector<Event> out;
  for (const Event& e : ev)
    if (e.what.rfind(prefix, 0) == 0) out.push_back(e);
  return out;
}

TEST(RunLoop, RowsFollowThePourAndTheLoadingCounts) {
  auto sim = test::build_or_fail(pressed_cubes());
  ASSERT_TRUE(sim);
  RunLoop loop(*sim, 7);
  Recorder rec;
  ASSERT_TRUE(loop.run(rec));
  ASSERT_EQ(sim->status(), RunStatus::kStopForce);  // stop.force_N under displacement control
  const std::vector<Event> rows = only(rec.events, "row");
  ASSERT_GE(rows.size(), 5u);
  // The pour: rows at the world steps 7, 14; the step that ends it (~15) is loading step 0 and has a row.
  std::size_t k = 0;
  while (k < rows.size() && rows[k].run_phase == Phase::kDeposition) {
    EXPECT_EQ(rows[k].step, 7 * static_cast<std::int64_t>(k + 1)) << k;
    ++k;
  }
  ASSERT_EQ(k, 2u);
  ASSERT_LT(k, rows.size());
  EXPECT_EQ(rows[k].loading_steps, 0);
  EXPECT_NE(rows[k].step % 7, 0);  // so the loading rows are off the world-step schedule
  // The loading: every 7 loading steps, then the stop's own row.
  for (std::size_t i = k + 1; i + 1 < rows.size(); ++i) {
    EXPECT_EQ(rows[i].loading_steps % 7, 0) << i;
    EXPECT_EQ(rows[i].step - rows[i - 1].step, 7) << i;
  }
  EXPECT_EQ(rows.back().step, sim->world().step_count());
  // One row per step at most.
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_LT(rows[i - 1].step, rows[i].step);
  EXPECT_EQ(loop.state().last_row_step, sim->world().step_count());
  EXPECT_EQ(loop.state().counters.steps, sim->world().step_count());
}

TEST(RunLoop, SnapshotsOnceEachInTheOrderCrossed) {
  auto sim = test::build_or_fail(pressed_cubes());
  ASSERT_TRUE(sim);
  RunLoop loop(*sim, 1000);
  Recorder rec;
  ASSERT_TRUE(loop.run(rec));
  const std::vector<Event> snaps = only(rec.events, "snapshot");
  std::vector<std::string> tags;
  for (const Event& e : snaps) tags.push_back(e.what.substr(9));
  // Heights high to low, then the loads low to high (the scene lists both the other way round); the
  // loads fire on the measured plate force under displacement control.
  ASSERT_EQ(tags, (std::vector<std::string>{"h0.0404m", "h0.0402m", "F15N", "F45N", "final"}));
  EXPECT_GE(snaps[2].plate_load, 15.0);
  EXPECT_LT(snaps[2].step, snaps[3].step);  // ~10 N per step: not both in one step
  EXPECT_GE(snaps[3].plate_load, 45.0);
  for (const Event& e : snaps) EXPECT_EQ(e.run_phase, Phase::kLoading);
  EXPECT_EQ(loop.state().height_done, (std::vector<std::uint8_t>{1, 1}));
  EXPECT_EQ(loop.state().load_done, (std::vector<std::uint8_t>{1, 1}));
}

TEST(RunLoop, EventsOfAStepAndTheStopSequenceInOrder) {
  auto sim = test::build_or_fail(pressed_cubes());
  ASSERT_TRUE(sim);
  RunLoop loop(*sim, 7);
  Recorder rec;
  ASSERT_TRUE(loop.run(rec));
  const std::vector<Event>& ev = rec.events;
  ASSERT_GE(ev.size(), 4u);
  // Every step ends with its "done"; nothing of a step comes after it.
  for (std::size_t i = 0; i + 3 < ev.size(); ++i)
    if (ev[i].what != "done") {
      EXPECT_EQ(ev[i].step, ev[i + 1].step) << i << " " << ev[i].what;
    }
  // The stop: the last step's own events, then its final row (unless it had its row on schedule), the final
  // snapshot, stopped; exactly one row for the last step either way.
  const std::size_t n = ev.size();
  EXPECT_EQ(ev[n - 2].what, "snapshot final");
  EXPECT_EQ(ev[n - 1].what, "stopped");
  const bool on_schedule = ev[n - 2].loading_steps % 7 == 0;
  EXPECT_EQ(ev[n - 3].what, on_schedule ? "done" : "row");
  int last_rows = 0;
  for (const Event& e : ev) last_rows += e.what == "row" && e.step == sim->world().step_count();
  EXPECT_EQ(last_rows, 1);
  // A loop on a stopped simulation emits the stop sequence only (no second row for the same step).
  RunLoop again(*sim, 7, loop.state());
  Recorder rec2;
  ASSERT_TRUE(again.run(rec2));
  ASSERT_EQ(rec2.events.size(), 2u);
  EXPECT_EQ(rec2.events[0].what, "snapshot final");
  EXPECT_EQ(rec2.events[1].what, "stopped");
}

// Interrupted after 20 steps and continued by a new loop from its state: the same events as one run.
TEST(RunLoop, AnInterruptedLoopContinuesFromItsState) {
  auto whole = test::build_or_fail(pressed_cubes());
  ASSERT_TRUE(whole);
  RunLoop one(*whole, 7);
  Recorder all;
  ASSERT_TRUE(one.run(all));

  auto sim = test::build_or_fail(pressed_cubes());
  ASSERT_TRUE(sim);
  RunLoop first(*sim, 7);
  Recorder part;
  int checks = 0;
  EXPECT_FALSE(first.run(part, [&] { return ++checks > 20; }));
  EXPECT_EQ(sim->world().step_count(), 20);
  RunLoop second(*sim, 7, first.state());
  EXPECT_TRUE(second.run(part));
  ASSERT_EQ(part.events.size(), all.events.size());
  for (std::size_t i = 0; i < all.events.size(); ++i) {
    EXPECT_EQ(part.events[i].what, all.events[i].what) << i;
    EXPECT_EQ(part.events[i].step, all.events[i].step) << i;
  }
  EXPECT_EQ(second.state().counters.steps, one.state().counters.steps);
  EXPECT_EQ(second.state().counters.total_gs_iterations, one.state().counters.total_gs_iterations);
}

// A restored run stopped by time.max_steps goes on when the (overridden) limit allows it, in its phase.
TEST(RunLoop, ARestoredStepLimitStopContinuesWhenTheLimitAllows) {
  Scene s = pressed_cubes();
  s.time.max_steps = 10;  // inside the pour
  auto sim = test::build_or_fail(s);
  ASSERT_TRUE(sim);
  RunLoop loop(*sim, 7);
  Recorder rec;
  ASSERT_TRUE(loop.run(rec));
  ASSERT_EQ(sim->status(), RunStatus::kMaxSteps);
  EXPECT_EQ(sim->phase(), Phase::kDone);
  EXPECT_EQ(sim->run_phase(), Phase::kDeposition);
  const Simulation::State st = sim->state();
  EXPECT_EQ(st.phase, Phase::kDeposition);
  // The same limit: still stopped after a restore.
  auto same = test::build_or_fail(s);
  same->restore(st, sim->world().state(), sim->world().bodies(), sim->breaks());
  EXPECT_EQ(same->status(), RunStatus::kMaxSteps);
  // A larger one: running again, in the pour.
  s.time.max_steps = 100;
  auto more = test::build_or_fail(s);
  more->restore(st, sim->world().state(), sim->world().bodies(), sim->breaks());
  EXPECT_EQ(more->status(), RunStatus::kRunning);
  EXPECT_EQ(more->phase(), Phase::kDeposition);
  more->step();
  EXPECT_EQ(more->world().step_count(), 11);
}

TEST(RunLoop, Tags) {
  EXPECT_EQ(height_tag(0.03), "h0.0300m");
  EXPECT_EQ(height_tag(0.0125), "h0.0125m");
  EXPECT_EQ(load_tag(54000.0), "F54000N");
  EXPECT_EQ(load_tag(7.5e3), "F7500N");
  // Issue 16: values of one list whose tags would be the same get exact ones; the others keep theirs.
  EXPECT_EQ(snapshot_tags({0.4, 0.3, 2.0}, false), (std::vector<std::string>{"F0.4N", "F0.3N", "F2N"}));
  EXPECT_EQ(snapshot_tags({0.03, 0.03001, 0.01}, true),
            (std::vector<std::string>{"h0.03m", "h0.03001m", "h0.0100m"}));
  EXPECT_EQ(snapshot_tags({54000.0, 54000.0}, false), (std::vector<std::string>{"F54000N", "F54000N"}));
}

// The solve's statuses are counted per step: with a cap of one sweep (Gauss-Seidel) or one Newton
// iteration (prox Newton) and a tolerance that one cannot reach, the pressed cubes' steps with contacts
// stop at the cap (Gauss-Seidel: most of them; a Newton step solves the sticking cubes exactly, so prox
// Newton reaches the cap only on some); every unconverged step has its reason (here only the cap), and
// only prox Newton counts Newton iterations.
TEST(RunLoop, CountsTheSolveStatusesOfItsSteps) {
  for (const FrictionMethod method : {FrictionMethod::kGaussSeidel, FrictionMethod::kProxNewton}) {
    Scene s = pressed_cubes();
    s.solver.method = method;
    s.solver.gs_tolerance = 1e-14;
    s.solver.gs_max_iterations = 1;
    s.solver.newton_warmup_sweeps = 0;
    s.solver.newton_max_iterations = 1;
    auto sim = test::build_or_fail(s);
    ASSERT_TRUE(sim);
    RunLoop loop(*sim, 1000);
    Recorder rec;
    ASSERT_TRUE(loop.run(rec));
    const StepCounters& k = loop.state().counters;
    EXPECT_GT(k.capped_steps, 0) << static_cast<int>(method);
    if (method == FrictionMethod::kGaussSeidel) {
      EXPECT_GT(k.capped_steps, k.steps / 2);
    }
    EXPECT_EQ(k.unconverged_steps, k.capped_steps + k.stalled_steps + k.failed_steps);
    EXPECT_EQ(k.failed_steps, 0);
    if (method == FrictionMethod::kGaussSeidel) {
      EXPECT_EQ(k.total_newton_iterations, 0);
      EXPECT_EQ(k.stalled_steps, 0);
    } else {
      EXPECT_GT(k.total_newton_iterations, 0);
    }
  }
  // A reachable tolerance: no step is counted.
  Scene reachable = pressed_cubes();
  reachable.solver.gs_tolerance = 1e-6;
  auto sim = test::build_or_fail(reachable);
  ASSERT_TRUE(sim);
  RunLoop loop(*sim, 1000);
  Recorder rec;
  ASSERT_TRUE(loop.run(rec));
  EXPECT_EQ(loop.state().counters.unconverged_steps, 0);
  EXPECT_EQ(loop.state().counters.capped_steps, 0);
}

}  // namespace
}  // namespace crush
