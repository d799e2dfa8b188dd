// The "Reductions" section of the validation report: every kept reduction sweep (the JSON files that
// scripts/reduction-sweep writes, reductions_<case>_<key>.json) as a table of each statistic against
// the swept value, with the case's wall time and the cheapest value that keeps every statistic within
// tolerance, so that the report shows what each CI reduction moves and what it saves.
#pragma once

#include <string>
#include <vector>

namespace crush::io {

struct ReductionSection {
  std::string markdown;             // empty when the folder holds no sweep
  std::vector<std::string> sweeps;  // the files read, in order (sorted by name)
};

// Reads every reductions_*.json in `dir` (sorted by name). When `image_dir` is not empty, each sweep's
// PNG beside its JSON is copied to image_dir/reductions/ and linked as reductions/<name>.png.
// A folder that does not exist gives an empty section. A file that is not a sweep (not JSON, a missing
// or mistyped key, lists of different lengths) throws std::runtime_error naming the file and the key.
ReductionSection reduction_section(const std::string& dir, const std::string& image_dir);

}  // namespace crush::io
