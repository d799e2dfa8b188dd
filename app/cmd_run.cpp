// crushbench run: a scene file (or a checkpoint) to a finished run on disk; see app/io/runner.h.
#include <iostream>
#include <cstdint>
#include <limits>
#include <memory>

#include "app/command.h"
#include "app/io/runner.h"
#include "app/io/scene_file.h"
#include "reference/fclib_io.h"

namespace {

struct RunCliOptions {
  crush::io::RunOptions run;
  std::int64_t seed = -1;
};

int run_run(RunCliOptions& o) {
  using crush::app::UsageError;
  if (o.seed >= 0) {
    o.run.has_seed = true;
    o.run.seed = static_cast<std::uint64_t>(o.seed);
  }
  if (o.run.resume_dir.empty() && o.run.scene_path.empty()) throw UsageError("give a SCENE file or --resume DIR");
  o.run.version = CRUSHBENCH_VERSION;
  // The world's problems are in body form: written as the FCLIB global form (M, H, w: a few kB where the
  // local W of a packing is megabytes), which read_fclib turns back into the same body form and W.
  o.run.write_fclib = [](const crush::FrictionContactProblem& p, const std::string& path) -> std::string {
    crush::FclibStatus s;
    if (!p.body_form.empty()) {
      crush::FclibGlobalProblem g;
      s = crush::body_form_to_global(p, g);
      if (s == crush::FclibStatus::kOk) s = crush::write_fclib_global(path, g, "crushbench run");
    } else {
      s = crush::write_fclib_local(p, path, "crushbench run");
    }
    return s == crush::FclibStatus::kOk ? std::string() : std::string(crush::to_string(s));
  };
  try {
    return crush::io::run_scene(o.run);
  } catch (const crush::io::SceneError& e) {
    throw UsageError(e.what());
  } catch (const crush::io::InputError& e) {
    throw UsageError(e.what());
  } catch (const crush::io::OutputError& e) {
    std::cerr << "crushbench run: error: " << e.what() << "\n";
    return crush::app::kExitFailure;
  }
}

const bool registered = crush::app::register_command(
    {"run", "Run a scene file to completion (outputs, snapshots, ParaView, checkpoints; --resume)", [](CLI::App& sub) {
       auto o = std::make_shared<RunCliOptions>();
       sub.add_option("scene", o->run.scene_path, "scene file (TOML)");
       sub.add_option("--out", o->run.out_dir, "output folder (created after the scene is validated)");
       sub.add_option("--set", o->run.overrides, "override a scene key: key=value (value a TOML literal or a word)")
           ->expected(1)
           ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
       sub.add_option("--seed", o->seed, "random seed (overrides the scene's seed)")->check(crush::app::seed_range());
       sub.add_option("--resume", o->run.resume_dir, "continue the run in DIR from DIR/checkpoint.bin");
       sub.add_flag("--quiet", o->run.quiet, "no progress line");
       return [o]() { return run_run(*o); };
     }});

}  // namespace
