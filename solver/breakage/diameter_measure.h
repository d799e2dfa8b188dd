// Which diameter d of a grain enters the Weibull scaling of the failure criterion, Eq. (4). One enum for
// the scene key breakage.diameter and for the rules.
#pragma once

#include <cstdint>

namespace crush {

enum class DiameterMeasure : std::uint8_t {
  kCircumscribed = 0,  // the smallest enclosing sphere of the vertices: the paper's "circumscribed sphere"
  kCentroid = 1,       // 2 max |v - centroid|: larger by ~10-15% for random grains (kept to measure the choice)
};
const char* to_string(DiameterMeasure m);

}  // namespace crush
