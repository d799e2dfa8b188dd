// Mathematical constants shared by solver/, validation/ and the tests.
#pragma once

namespace crush {

// pi to double precision (the same double as POSIX's M_PI, which is not standard C++17).
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace crush
