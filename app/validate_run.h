// The validation run of `crushbench validate` as a function, so that other subcommands (compare-rules)
// run the same realisations through the same runner and report.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "solver/scene/scene.h"
#include "validation/cases/case.h"
#include "validation/ensemble.h"

namespace crush::io {
class MpiSession;
}

namespace crush::app {

struct ValidateOptions {
  std::string tier = "ci";
  std::string out;
  std::string data_dir = CRUSHBENCH_DATA_DIR;
  std::string python = CRUSHBENCH_PYTHON_EXE;
  std::vector<std::string> only;
  std::vector<std::string> set;                   // --set SCENE:key=value on the tier's scenes
  std::vector<std::string> set_single, set_bed;   // --set-single / --set-bed key=value: single_grain: / packed_bed:
  std::string records_from;                        // evaluate the records kept in this folder instead of running
  bool no_plots = false;
  bool resume = false;
  bool print_report = true;                        // report.md on stdout
  io::MpiSession* session = nullptr;               // the process's session (one per process); null: its own
  std::string reductions = std::string(CRUSHBENCH_DATA_DIR) + "/../benchmarks/results/vm/reductions";
  bool reductions_given = false;  // --reductions on the command line (then the folder must exist)
};

// What a run kept for its caller (rank 0 only): the selected cases' names, each case's first realisation in
// `todo` (plus the end), the realisations' scenes and records in that order.
struct ValidateRun {
  std::vector<std::string> cases;
  std::vector<std::size_t> first;
  std::vector<Scene> todo;
  std::vector<validation::RunRecord> records;
  validation::Tier tier = validation::Tier::kCi;
  validation::Published published;
  double wall_s = 0.0;
};

// Runs and writes the report as `crushbench validate` does (throws UsageError on bad input); its exit code.
int run_validation(const ValidateOptions& o, ValidateRun* keep);

}  // namespace crush::app
