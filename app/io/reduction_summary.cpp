#include "app/io/reduction_summary.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace crush::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void bad(const std::string& file, const std::string& what) {
  throw std::runtime_error("reduction sweep '" + file + "': " + what);
}

const json& need(const json& j, const char* key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) bad(file, std::string("missing key '") + key + "'");
  return j.at(key);
}

std::string number(const json& v) {
  if (v.is_null()) return "-";
  if (!v.is_number()) return v.dump();
  std::ostringstream s;
  s << std::setprecision(4) << v.get<double>();
  return s.str();
}

std::string sweep_markdown(const json& j, const std::string& file, const std::string& image) {
  const json& values = need(j, "values", file);
  const json& stats = need(j, "statistics", file);
  const json& walls = need(j, "wall_time_s", file);
  if (!values.is_array() || values.empty()) bad(file, "'values' must be a non-empty list");
  if (!walls.is_array() || walls.size() != values.size()) bad(file, "'wall_time_s' must list one time per value");
  if (!stats.is_object()) bad(file, "'statistics' must be an object");
  const std::size_t n = values.size();
  const std::string kase = need(j, "case", file).get<std::string>();
  const std::string key = need(j, "key", file).get<std::string>();
  std::ostringstream md;
  md << "### " << kase << " against `" << key << "`";
  if (j.contains("tier") && j["tier"].is_string()) md << " (tier " << j["tier"].get<std::string>() << ")";
  md << "\n\n";
  if (j.contains("measured_with") && j["measured_with"].is_string())
    md << "Measured with: " << j["measured_with"].get<std::string>() << ".\n\n";
  md << "| statistic | published | tolerance |";
  for (const json& v : values) md << " " << (v.is_string() ? v.get<std::string>() : v.dump()) << " |";
  md << "\n| --- | --- | --- |";
  for (std::size_t i = 0; i < n; ++i) md << " --- |";
  md << "\n";
  for (const auto& [name, s] : stats.items()) {
    const json& meas = need(s, "measured", file + " " + name);
    const json& pass = need(s, "pass", file + " " + name);
    if (!meas.is_array() || meas.size() != n || !pass.is_array() || pass.size() != n)
      bad(file, "statistic '" + name + "': 'measured' and 'pass' must list one entry per value");
    // Optional (sweeps written since the three outcomes): the outcome per value, and whether it agrees with the
    // sweep's reference value.
    const json outcome = s.value("outcome", json());
    const json agrees = s.value("agrees", json());
    if ((!outcome.is_null() && (!outcome.is_array() || outcome.size() != n)) ||
        (!agrees.is_null() && (!agrees.is_array() || agrees.size() != n)))
      bad(file, "statistic '" + name + "': 'outcome' and 'agrees' must list one entry per value");
    md << "| " << name << " | " << number(s.value("published", json())) << " | " << number(s.value("tolerance", json()))
       << " |";
    for (std::size_t i = 0; i < n; ++i) {
      md << " " << number(meas[i]);
      if (!outcome.is_null() && outcome[i].is_string()) {
        const std::string o = outcome[i].get<std::string>();
        if (o == "not reproduced") md << " **(not reproduced)**";
        if (o == "inconclusive") md << " (inconclusive)";
      } else if (pass[i].is_boolean() && !pass[i].get<bool>()) {
        md << " **(fail)**";
      }
      if (!agrees.is_null() && agrees[i].is_boolean() && !agrees[i].get<bool>()) md << " *moved*";
      md << " |";
    }
    md << "\n";
  }
  md << "| case wall time (s) | | |";
  for (const json& w : walls) md << " " << number(w) << " |";
  md << "\n\nCheapest value keeping every statistic within tolerance: ";
  const json cheapest = j.value("cheapest_passing", json());
  md << (cheapest.is_null() ? std::string("none") : (cheapest.is_string() ? cheapest.get<std::string>() : cheapest.dump()))
     << ".\n\n";
  if (j.contains("reference") && !j["reference"].is_null()) {
    const json& ref = j["reference"];
    const json agreeing = j.value("cheapest_agreeing", json());
    const auto text = [](const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); };
    // With --bootstrap the sweep judged moves by intervals over the realisations (scripts/reduction-sweep).
    const json boot = j.value("bootstrap", json(0));
    const long resamples = boot.is_number_integer() ? boot.get<long>() : 0;
    const std::string intervals =
        resamples > 0 ? "95% intervals over the realisations (their records resampled " + std::to_string(resamples) +
                            " times; the case's own where a value has none)"
                      : "95% intervals";
    md << "Reference (the most accurate value): " << text(ref)
       << ". *moved*: differs from the reference by more than the combined " << intervals
       << " (by more than the tolerance without an interval; another outcome for a bound). Cheapest value whose "
          "statistics all agree with the reference: "
       << (agreeing.is_null() ? std::string("none") : text(agreeing)) << ".\n\n";
  }
  if (!image.empty()) md << "![" << kase << " against " << key << "](" << image << ")\n\n";
  return md.str();
}

}  // namespace

ReductionSection reduction_section(const std::string& dir, const std::string& image_dir) {
  ReductionSection out;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return out;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("reductions_", 0) == 0 && e.path().extension() == ".json")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return out;
  std::ostringstream md;
  md << "## Reductions\n\n"
     << "What each CI reduction moves: kept sweeps of one validation case over one scene key (read from `" << dir
     << "`, written by `scripts/reduction-sweep`). Wall times are those of the machine and moment of the sweep; "
        "compare them within one sweep.\n\n";
  for (const fs::path& f : files) {
    std::ifstream in(f);
    json j;
    try {
      j = json::parse(in);
    } catch (const std::exception& e) {
      bad(f.string(), std::string("not JSON: ") + e.what());
    }
    std::string image;
    fs::path png = f;
    png.replace_extension(".png");
    if (!image_dir.empty() && fs::exists(png)) {
      fs::create_directories(fs::path(image_dir) / "reductions");
      fs::copy_file(png, fs::path(image_dir) / "reductions" / png.filename(), fs::copy_options::overwrite_existing);
      image = "reductions/" + png.filename().string();
    }
    try {
      md << sweep_markdown(j, f.string(), image);
    } catch (const json::exception& e) {
      bad(f.string(), std::string("wrong type: ") + e.what());
    }
    out.sweeps.push_back(f.string());
  }
  out.markdown = md.str();
  return out;
}

}  // namespace crush::io
