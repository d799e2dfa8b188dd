// Test helper: the paper's numbers from the real data/published/iliev2019.toml, flattened to dotted keys
// ("strength_scaling.force_exponent") as `crushbench validate` does, for the case tests.
#pragma once

#ifndef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 1
#endif
#include <toml++/toml.h>

#include <string>

#include "validation/cases/case.h"

namespace crush::validation::test_data {

inline void flatten(const toml::table& t, const std::string& prefix, Published& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) flatten(*sub, key, out);
    else if (auto d = v.value<double>()) out[key] = *d;
  }
}

inline const Published& published() {
  static const Published p = [] {
    Published out;
    flatten(toml::parse_file(CRUSHBENCH_SOURCE_DIR "/data/published/iliev2019.toml"), "", out);
    return out;
  }();
  return p;
}

}  // namespace crush::validation::test_data
