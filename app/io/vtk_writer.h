// ParaView output, written as VTK XML (ASCII) by hand: no VTK library in C++.
//   vtk/grains_<n>.vtp  PolyData: every grain's faces as polygons (world frame), cell data
//                       body_id (Int64) and generation (Int32) per face.
//   vtk/forces_<n>.vtp  PolyData: one line per touching pair with a non-zero normal force: centre to
//                       centre for two grains, grain centre to the force-weighted contact point for a
//                       wall; cell data normal_force_N (Float64).
//   series.pvd          a Collection of both (part 0 grains, part 1 forces) with the simulated time.
// <n> is the world step count, zero-padded to 8 digits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/io/atomic_file.h"
#include "app/io/checkpoint.h"
#include "solver/dynamics/world.h"

namespace crush::io {

struct VtkCounts {
  std::int64_t points = 0;
  std::int64_t cells = 0;  // polygons (grains) or lines (forces)
};

std::string grains_vtp(const World& world, VtkCounts* counts = nullptr);
std::string forces_vtp(const World& world, VtkCounts* counts = nullptr);
std::string series_pvd(const std::vector<PvdEntry>& frames);
std::string vtk_frame_name(const char* kind, std::int64_t frame);  // "vtk/grains_00000100.vtp"

// Writes vtk/grains_<n>.vtp and vtk/forces_<n>.vtp under `dir` (creating vtk/).
IoStatus write_vtk_frame(const std::string& dir, std::int64_t frame, const World& world);
IoStatus write_series_pvd(const std::string& dir, const std::vector<PvdEntry>& frames);

}  // namespace crush::io
