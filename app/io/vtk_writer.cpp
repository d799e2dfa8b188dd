#include "app/io/vtk_writer.h"

#include <filesystem>
#include <map>
#include <sstream>

#include "app/io/writers.h"
#include "solver/scene/observers.h"

namespace crush::io {
namespace {

void header(std::ostringstream& s, std::int64_t points, std::int64_t lines, std::int64_t polys) {
  s << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    << "  <PolyData>\n"
    << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << lines
    << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << polys << "\">\n";
}

void footer(std::ostringstream& s) { s << "    </Piece>\n  </PolyData>\n</VTKFile>\n"; }

void points_block(std::ostringstream& s, const std::vector<Vec3>& pts) {
  s << "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : pts)
    s << "          " << format_double(p.x()) << ' ' << format_double(p.y()) << ' ' << format_double(p.z()) << '\n';
  s << "        </DataArray>\n      </Points>\n";
}

void cells_block(std::ostringstream& s, const char* tag, const std::vector<std::int64_t>& conn,
                 const std::vector<std::int64_t>& offsets) {
  s << "      <" << tag << ">\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n         ";
  for (std::int64_t c : conn) s << ' ' << c;
  s << "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n         ";
  for (std::int64_t o : offsets) s << ' ' << o;
  s << "\n        </DataArray>\n      </" << tag << ">\n";
}

}  // namespace

std::string grains_vtp(const World& world, VtkCounts* counts) {
  std::vector<Vec3> pts;
  std::vector<std::int64_t> conn, offsets, ids;
  std::vector<int> gens;
  for (const Body& b : world.bodies()) {
    const auto base = static_cast<std::int64_t>(pts.size());
    for (const Vec3& v : b.shape->vertices()) pts.push_back(b.pose.apply(v));
    for (int f = 0; f < b.shape->face_count(); ++f) {
      for (int i : b.shape->face(f)) conn.push_back(base + i);
      offsets.push_back(static_cast<std::int64_t>(conn.size()));
      ids.push_back(b.id);
      gens.push_back(b.generation);
    }
  }
  std::ostringstream s;
  header(s, static_cast<std::int64_t>(pts.size()), 0, static_cast<std::int64_t>(offsets.size()));
  points_block(s, pts);
  cells_block(s, "Polys", conn, offsets);
  s << "      <CellData Scalars=\"generation\">\n        <DataArray type=\"Int32\" Name=\"generation\" format=\"ascii\">\n"
    << "         ";
  for (int g : gens) s << ' ' << g;
  s << "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"body_id\" format=\"ascii\">\n         ";
  for (std::int64_t id : ids) s << ' ' << id;
  s << "\n        </DataArray>\n      </CellData>\n";
  footer(s);
  if (counts) *counts = {static_cast<std::int64_t>(pts.size()), static_cast<std::int64_t>(offsets.size())};
  return s.str();
}

std::string forces_vtp(const World& world, VtkCounts* counts) {
  std::map<std::int64_t, Vec3> centre;
  for (const Body& b : world.bodies()) centre[b.id] = b.pose.translation;
  std::vector<Vec3> pts;
  std::vector<std::int64_t> conn, offsets;
  std::vector<double> force;
  for (const ContactPairRecord& r : contact_pairs(world, true)) {
    const auto ib = centre.find(r.id_b);
    if (ib == centre.end()) continue;
    Vec3 from = r.point;
    if (r.id_a >= 0) {
      const auto ia = centre.find(r.id_a);
      if (ia == centre.end()) continue;
      from = ia->second;
    }
    conn.push_back(static_cast<std::int64_t>(pts.size()));
    pts.push_back(from);
    conn.push_back(static_cast<std::int64_t>(pts.size()));
    pts.push_back(ib->second);
    offsets.push_back(static_cast<std::int64_t>(conn.size()));
    force.push_back(r.normal_force_N);
  }
  std::ostringstream s;
  header(s, static_cast<std::int64_t>(pts.size()), static_cast<std::int64_t>(offsets.size()), 0);
  points_block(s, pts);
  cells_block(s, "Lines", conn, offsets);
  s << "      <CellData Scalars=\"normal_force_N\">\n"
    << "        <DataArray type=\"Float64\" Name=\"normal_force_N\" format=\"ascii\">\n         ";
  for (double f : force) s << ' ' << format_double(f);
  s << "\n        </DataArray>\n      </CellData>\n";
  footer(s);
  if (counts) *counts = {static_cast<std::int64_t>(pts.size()), static_cast<std::int64_t>(offsets.size())};
  return s.str();
}

std::string vtk_frame_name(const char* kind, std::int64_t frame) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "vtk/%s_%08lld.vtp", kind, static_cast<long long>(frame));
  return buf;
}

std::string series_pvd(const std::vector<PvdEntry>& frames) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "  <Collection>\n";
  for (const PvdEntry& e : frames) {
    s << "    <DataSet timestep=\"" << format_double(e.time_s) << "\" group=\"\" part=\"0\" file=\""
      << vtk_frame_name("grains", e.frame) << "\"/>\n";
    s << "    <DataSet timestep=\"" << format_double(e.time_s) << "\" group=\"\" part=\"1\" file=\""
      << vtk_frame_name("forces", e.frame) << "\"/>\n";
  }
  s << "  </Collection>\n</VTKFile>\n";
  return s.str();
}

IoStatus write_vtk_frame(const std::string& dir, std::int64_t frame, const World& world) {
  std::error_code ec;
  std::filesystem::create_directories(dir + "/vtk", ec);
  if (ec) return IoStatus::kOpenFailed;
  const IoStatus a = write_file_atomic(dir + "/" + vtk_frame_name("grains", frame), grains_vtp(world), Durability::kNoFsync);
  if (a != IoStatus::kOk) return a;
  return write_file_atomic(dir + "/" + vtk_frame_name("forces", frame), forces_vtp(world), Durability::kNoFsync);
}

IoStatus write_series_pvd(const std::string& dir, const std::vector<PvdEntry>& frames) {
  return write_file_atomic(dir + "/series.pvd", series_pvd(frames), Durability::kNoFsync);
}

}  // namespace crush::io
