#include "solver/geometry/hull.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>

#include <Eigen/Eigenvalues>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "solver/common/tolerances.h"
#include "solver/geometry/polygon.h"

namespace crush {

HullResult convex_hull(const std::vector<Vec3>& points) {
  HullResult result;
  for (const Vec3& p : points)
    if (!p.allFinite()) {
      result.status = GeometryStatus::kInvalidInput;
      return result;
    }
  if (points.size() < 4) {
    result.status = GeometryStatus::kTooFewPoints;
    return result;
  }
  // Coplanar and collinear sets are named before Qhull sees them: the smallest principal extent of the
  // point cloud against the largest.
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Mat3 cov = Mat3::Zero();
  for (const Vec3& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  double lo_ext = 1e300, hi_ext = 0.0;
  for (int k = 0; k < 3; ++k) {
    double mn = 1e300, mx = -1e300;
    for (const Vec3& p : points) {
      const double s = es.eigenvectors().col(k).dot(p - mean);
      mn = std::min(mn, s);
      mx = std::max(mx, s);
    }
    lo_ext = std::min(lo_ext, mx - mn);
    hi_ext = std::max(hi_ext, mx - mn);
  }
  if (!(hi_ext > 0.0)) {
    result.status = GeometryStatus::kTooFewPoints;  // all points coincide
    return result;
  }
  if (lo_ext < tol::kHullCoplanarRatio * hi_ext) {
    result.status = GeometryStatus::kCoplanar;
    return result;
  }

  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const Vec3& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});

  // Qhull reports through FILE streams; give it an in-memory sink so nothing is printed.
  char* sink_buf = nullptr;
  std::size_t sink_len = 0;
  FILE* sink = open_memstream(&sink_buf, &sink_len);

  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, sink);
  // Default merging (C-0) joins coplanar facets into polygonal faces: a cube has 6 quads, not 12 triangles.
  char options[] = "qhull";
  const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, options, sink, sink);

  std::vector<std::vector<int>> faces;
  std::vector<Vec3> face_normals;
  std::map<int, int> remap;  // Qhull point id -> our vertex index
  std::vector<Vec3> vertices;
  if (exitcode == qh_ERRnone) {
    facetT* facet;
    FORALLfacets {
      std::vector<int> face;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) {
        const int id = qh_pointid(qh, vertex->point);
        auto it = remap.find(id);
        if (it == remap.end()) {
          it = remap.emplace(id, static_cast<int>(vertices.size())).first;
          vertices.push_back(points[static_cast<std::size_t>(id)]);
        }
        face.push_back(it->second);
      }
      faces.push_back(std::move(face));
      face_normals.emplace_back(facet->normal[0], facet->normal[1], facet->normal[2]);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (sink) std::fclose(sink);
  std::free(sink_buf);

  if (exitcode == qh_ERRsingular) {
    result.status = GeometryStatus::kCoplanar;
    return result;
  }
  if (exitcode != qh_ERRnone) {
    result.status = GeometryStatus::kDegenerateHull;
    return result;
  }
  // Vertex order: by Qhull point id, so the hull does not depend on Qhull's internal facet order.
  std::vector<int> by_id(vertices.size());
  {
    int k = 0;
    for (const auto& [id, idx] : remap) by_id[static_cast<std::size_t>(idx)] = k++;
  }
  std::vector<Vec3> sorted_vertices(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) sorted_vertices[static_cast<std::size_t>(by_id[i])] = vertices[i];
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int& i : faces[f]) i = by_id[static_cast<std::size_t>(i)];
    order_polygon_ccw(faces[f], sorted_vertices, face_normals[f]);
    // Start each loop at its smallest index; faces sorted by that loop: a canonical description.
    std::rotate(faces[f].begin(), std::min_element(faces[f].begin(), faces[f].end()), faces[f].end());
  }
  std::sort(faces.begin(), faces.end());
  result.status = ConvexPolyhedron::from_faces(std::move(sorted_vertices), faces, result.polyhedron);
  if (result.status != GeometryStatus::kOk && result.status != GeometryStatus::kCoplanar)
    result.status = GeometryStatus::kDegenerateHull;
  return result;
}

}  // namespace crush
