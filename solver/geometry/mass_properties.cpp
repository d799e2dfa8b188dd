#include "solver/geometry/mass_properties.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "solver/common/constants.h"
#include "solver/geometry/enclosing_sphere.h"

namespace crush {

MassProperties compute_mass_properties(const ConvexPolyhedron& p, double density) {
  MassProperties mp;
  if (p.vertex_count() == 0) return mp;
  // Divergence theorem as a sum of tetrahedra (ref, a, b, c) over a fan of each face. The reference
  // point is the vertex mean, so that the sums do not lose digits to a far-away origin (translation
  // invariance to 1e-12 relative needs this).
  Vec3 ref = Vec3::Zero();
  for (const Vec3& v : p.vertices()) ref += v;
  ref /= static_cast<double>(p.vertex_count());

  double six_v = 0.0;
  Vec3 first = Vec3::Zero();   // sum over tets of 6V * (a + b + c)  (ref at origin)
  Mat3 second = Mat3::Zero();  // sum over tets of 6V * (sum v v^T + (sum v)(sum v)^T)
  for (int f = 0; f < p.face_count(); ++f) {
    const IndexRange face = p.face(f);
    const Vec3 a = p.vertex(face[0]) - ref;
    for (int k = 1; k + 1 < face.size(); ++k) {
      const Vec3 b = p.vertex(face[k]) - ref;
      const Vec3 c = p.vertex(face[k + 1]) - ref;
      const double d = a.dot(b.cross(c));  // 6 x signed tetra volume
      const Vec3 s = a + b + c;
      six_v += d;
      first += d * s;
      second += d * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
  }
  const double volume = six_v / 6.0;
  mp.volume = volume;
  mp.mass = density * volume;
  if (!(volume > 0.0)) return mp;
  // Tetra (0, a, b, c): integral of x = V (a+b+c)/4; integral of x x^T = V/20 (sum v v^T + s s^T).
  const Vec3 centroid_rel = (first / 6.0 / 4.0) / volume;
  const Mat3 c_ref = second / 6.0 / 20.0;                           // integral of r r^T about ref
  const Mat3 c_com = c_ref - volume * centroid_rel * centroid_rel.transpose();  // shifted to the centroid
  mp.centroid = ref + centroid_rel;
  mp.inertia = density * (c_com.trace() * Mat3::Identity() - c_com);
  mp.inertia = 0.5 * (mp.inertia + mp.inertia.transpose()).eval();
  principal_frame(mp.inertia, mp.principal_moments, mp.principal_axes);
  return mp;
}

void principal_frame(const Mat3& tensor, Vec3& moments_desc, Mat3& axes) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(tensor);
  // Eigen returns ascending eigenvalues; the paper orders I1 >= I2 >= I3.
  for (int k = 0; k < 3; ++k) {
    moments_desc[k] = es.eigenvalues()[2 - k];
    Vec3 axis = es.eigenvectors().col(2 - k);
    // Sign convention: the largest-magnitude component positive (deterministic frames).
    int big = 0;
    axis.cwiseAbs().maxCoeff(&big);
    if (axis[big] < 0.0) axis = -axis;
    axes.col(k) = axis;
  }
  axes.col(2) = axes.col(0).cross(axes.col(1));
}

GrainMeasures measure_grain(const ConvexPolyhedron& p, double density) {
  GrainMeasures g;
  g.mass = compute_mass_properties(p, density);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& v : p.vertices()) {
    const Vec3 local = g.mass.principal_axes.transpose() * (v - g.mass.centroid);
    lo = lo.cwiseMin(local);
    hi = hi.cwiseMax(local);
  }
  const Vec3 ext = hi - lo;
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int i, int j) { return ext[i] < ext[j] || (ext[i] == ext[j] && i < j); });
  for (int k = 0; k < 3; ++k) {
    g.extents[k] = ext[order[static_cast<std::size_t>(k)]];
    g.extent_axes.col(k) = g.mass.principal_axes.col(order[static_cast<std::size_t>(k)]);
  }
  g.centroid_diameter = 2.0 * p.max_distance_from(g.mass.centroid);
  g.circumscribed_diameter = circumscribed_diameter(p.vertices(), g.centroid_diameter);
  g.volume_equivalent_diameter = std::cbrt(6.0 * g.mass.volume / kPi);
  return g;
}

}  // namespace crush
