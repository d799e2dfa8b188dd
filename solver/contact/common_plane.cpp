// Common plane = the plane of maximum separation of two convex bodies (Cundall 1988). Its value is
// the signed gap: for disjoint bodies the maximum separation equals the Euclidean distance (the
// plane through the midpoint of the closest points, normal to them); for overlapping bodies it is
// minus the penetration depth (the minimum translation distance), attained at a face of the Minkowski
// difference M = B - A. So the search is GJK (distance, exact on polytopes) for separated pairs and
// EPA (the closest face of M to the origin, with a lower/upper-bound certificate) for overlapping
// ones. Everything runs in A's body frame (see cp_pair.h).
#include "solver/contact/common_plane.h"

#include <algorithm>
#include <cmath>

#include "solver/contact/contact_tolerances.h"
#include "solver/contact/cp_epa.h"
#include "solver/contact/cp_gjk.h"
#include "solver/contact/cp_manifold.h"
#include "solver/contact/cp_pair.h"
#include "solver/contact/cp_sat.h"

namespace crush {

const char* to_string(CommonPlanePath p) {
  switch (p) {
    case CommonPlanePath::kNone: return "none";
    case CommonPlanePath::kGjk: return "gjk";
    case CommonPlanePath::kGjkEpa: return "gjk_epa";
    case CommonPlanePath::kWarmEpa: return "warm_epa";
    case CommonPlanePath::kWarmFace: return "warm_face";
    case CommonPlanePath::kWarmGjk: return "warm_gjk";
    case CommonPlanePath::kFallbackSat: return "fallback_sat";
    case CommonPlanePath::kFallbackDistance: return "fallback_distance";
  }
  return "unknown";
}

namespace {

bool finite_pose(const Pose& p) {
  return p.rotation.coeffs().allFinite() && p.translation.allFinite() && p.rotation.squaredNorm() > 0.0;
}

// Stores the polytope EPA concluded on, with `closest` (the certified face) as face 0, its vertices as 0, 1, 2 in
// the face's order and, as vertex 3, the polytope's vertex farthest below that face (the apex of the warm
// certificate, cp::epa_warm_face). Faces keep their vertex order and their relative order; the other vertices
// are numbered in the order the faces first use them.
void store_polytope(const cp::EpaPolytope& poly, int closest, CommonPlaneCache& c) {
  int map[cp::kEpaMaxVertices];
  int face_map[cp::kEpaMaxFaces];
  bool used[cp::kEpaMaxVertices];
  for (int k = 0; k < poly.vertex_count; ++k) {
    map[k] = -1;
    used[k] = false;
  }
  for (int f = 0; f < poly.face_count; ++f)
    if (poly.face[static_cast<std::size_t>(f)].alive)
      for (int v : poly.face[static_cast<std::size_t>(f)].v) used[v] = true;
  const cp::EpaFace& base = poly.face[static_cast<std::size_t>(closest)];
  int nv = 0, nf = 0;
  for (int v : base.v) map[v] = nv++;
  int apex = -1;
  double apex_height = 0.0;
  for (int k = 0; k < poly.vertex_count; ++k) {
    if (!used[k] || map[k] >= 0) continue;
    const double h = base.n.dot(poly.vert[static_cast<std::size_t>(k)].p);
    if (apex < 0 || h < apex_height) {
      apex = k;
      apex_height = h;
    }
  }
  if (apex >= 0) map[apex] = nv++;
  face_map[closest] = nf++;
  for (int f = 0; f < poly.face_count; ++f) {
    if (f == closest) continue;
    face_map[f] = -1;
    if (!poly.face[static_cast<std::size_t>(f)].alive) continue;
    face_map[f] = nf++;
    for (int v : poly.face[static_cast<std::size_t>(f)].v)
      if (map[v] < 0) map[v] = nv++;
  }
  if (nv > CommonPlaneCache::kMaxPolytopeVertices || nf > CommonPlaneCache::kMaxPolytopeFaces) {
    c.feature_kind = CommonPlaneFeature::kPolytopeTooLarge;
    c.polytope_vertices = 0;
    c.polytope_faces = 0;
    return;
  }
  for (int k = 0; k < poly.vertex_count; ++k) {
    if (map[k] < 0) continue;
    c.polytope_a[static_cast<std::size_t>(map[k])] = static_cast<std::int16_t>(poly.vert[static_cast<std::size_t>(k)].ia);
    c.polytope_b[static_cast<std::size_t>(map[k])] = static_cast<std::int16_t>(poly.vert[static_cast<std::size_t>(k)].ib);
  }
  for (int f = 0; f < poly.face_count; ++f) {
    if (face_map[f] < 0) continue;
    const cp::EpaFace& F = poly.face[static_cast<std::size_t>(f)];
    auto& out = c.polytope_face[static_cast<std::size_t>(face_map[f])];
    std::uint8_t packed = 0;
    for (int e = 0; e < 3; ++e) {
      out[static_cast<std::size_t>(e)] = static_cast<std::uint8_t>(map[F.v[static_cast<std::size_t>(e)]]);
      out[static_cast<std::size_t>(3 + e)] = static_cast<std::uint8_t>(face_map[F.adj[static_cast<std::size_t>(e)]]);
      packed = static_cast<std::uint8_t>(packed | (F.adj_edge[static_cast<std::size_t>(e)] << (2 * e)));
    }
    out[6] = packed;
  }
  c.feature_kind = CommonPlaneFeature::kOverlapping;
  c.polytope_vertices = nv;
  c.polytope_faces = nf;
}

// The warm certificate's four points (cp::epa_warm_face): the cached polytope's vertices 0-3 (face 0 and the
// apex, see store_polytope). False when the cache holds no such points for these shapes.
bool load_warm_face(const CommonPlaneCache& c, const ConvexPolyhedron& a, const ConvexPolyhedron& b, int (&ia)[4],
                    int (&ib)[4]) {
  if (c.polytope_vertices < 4 || c.polytope_faces < 4) return false;
  const auto& f0 = c.polytope_face[0];
  if (f0[0] != 0 || f0[1] != 1 || f0[2] != 2) return false;
  for (int k = 0; k < 4; ++k) {
    ia[k] = c.polytope_a[static_cast<std::size_t>(k)];
    ib[k] = c.polytope_b[static_cast<std::size_t>(k)];
    if (ia[k] < 0 || ia[k] >= a.vertex_count() || ib[k] < 0 || ib[k] >= b.vertex_count()) return false;
  }
  return true;
}

bool load_polytope(const CommonPlaneCache& c, const ConvexPolyhedron& a, const ConvexPolyhedron& b,
                   cp::EpaPolytope& poly) {
  if (c.polytope_vertices < 4 || c.polytope_faces < 4) return false;
  poly.vertex_count = c.polytope_vertices;
  poly.face_count = c.polytope_faces;
  poly.free_count = 0;
  for (int k = 0; k < poly.vertex_count; ++k) {
    cp::EpaVertex& m = poly.vert[static_cast<std::size_t>(k)];
    m.ia = c.polytope_a[static_cast<std::size_t>(k)];
    m.ib = c.polytope_b[static_cast<std::size_t>(k)];
    // A cache from another pair (or a changed shape) must not index out of range.
    if (m.ia < 0 || m.ia >= a.vertex_count() || m.ib < 0 || m.ib >= b.vertex_count()) return false;
  }
  for (int f = 0; f < poly.face_count; ++f) {
    const auto& in = c.polytope_face[static_cast<std::size_t>(f)];
    cp::EpaFace& F = poly.face[static_cast<std::size_t>(f)];
    for (int e = 0; e < 3; ++e) {
      F.v[static_cast<std::size_t>(e)] = in[static_cast<std::size_t>(e)];
      F.adj[static_cast<std::size_t>(e)] = in[static_cast<std::size_t>(3 + e)];
      F.adj_edge[static_cast<std::size_t>(e)] = static_cast<std::uint8_t>((in[6] >> (2 * e)) & 3);
      if (F.v[static_cast<std::size_t>(e)] >= poly.vertex_count || F.adj[static_cast<std::size_t>(e)] >= poly.face_count)
        return false;
    }
  }
  return true;
}

}  // namespace

ContactResult common_plane_contact(const ConvexPolyhedron& a, const Pose& pose_a, const ConvexPolyhedron& b,
                                   const Pose& pose_b, const CommonPlaneOptions& options, CommonPlaneCache* cache) {
  return common_plane_contact_with_stats(a, pose_a, b, pose_b, options, cache, nullptr);
}

ContactResult common_plane_contact_with_stats(const ConvexPolyhedron& a, const Pose& pose_a,
                                              const ConvexPolyhedron& b, const Pose& pose_b,
                                              const CommonPlaneOptions& options, CommonPlaneCache* cache,
                                              CommonPlaneStats* stats) {
  ContactResult res;
  CommonPlaneStats st;
  if (!finite_pose(pose_a) || !finite_pose(pose_b) || !std::isfinite(options.manifold_tolerance) ||
      options.manifold_tolerance < 0.0 || !std::isfinite(options.tolerance) || options.tolerance < 0.0 ||
      !std::isfinite(options.gjk_tolerance) || options.gjk_tolerance < 0.0) {
    res.status = ContactStatus::kInvalidInput;
    if (stats) *stats = st;
    return res;
  }
  if (a.vertex_count() < 4 || b.vertex_count() < 4 || a.face_count() < 4 || b.face_count() < 4) {
    res.status = ContactStatus::kDegenerate;
    if (stats) *stats = st;
    return res;
  }
  const Mat3 ra = pose_a.rotation.normalized().toRotationMatrix();
  const Mat3 rb = pose_b.rotation.normalized().toRotationMatrix();
  cp::Pair pair;
  pair.a = &a;
  pair.b = &b;
  pair.r = ra.transpose() * rb;
  pair.t = ra.transpose() * (pose_b.translation - pose_a.translation);   // the one far-origin cancellation
  pair.scale = std::sqrt(std::max(a.origin_radius_squared(), b.origin_radius_squared()));
  pair.epa_stop = options.tolerance;
  pair.gjk_relative = options.gjk_tolerance;
  if (!(pair.scale > 0.0) || !std::isfinite(pair.scale)) {
    res.status = ContactStatus::kDegenerate;
    if (stats) *stats = st;
    return res;
  }
  const bool warm = cache != nullptr && cache->valid && options.warm_start;
  if (warm) {
    if (cache->feature_a >= 0 && cache->feature_a < a.vertex_count()) pair.hint_a = cache->feature_a;
    if (cache->feature_b >= 0 && cache->feature_b < b.vertex_count()) pair.hint_b = cache->feature_b;
  }
  const int max_it = options.max_iterations > 0 ? options.max_iterations : 64;

  Vec3 n = Vec3::UnitZ();   // A frame
  double gap = 0.0;
  bool done = false;
  cp::EpaPolytope poly;
  bool have_polytope = false;
  bool polytope_unchanged = false;   // warm EPA certified without adding a vertex: the cache already holds it
  cp::Simplex last_simplex;
  bool separated = false;

  int closest_face = -1;   // the face EPA concluded on (store_polytope puts it first)
  // An EPA conclusion (converged): the contact normal is minus M's outward normal there, the gap minus the depth.
  const auto conclude = [&](const cp::EpaResult& er, CommonPlanePath path) {
    n = -er.u;
    gap = -er.depth;
    done = true;
    closest_face = er.face;
    st.path = path;
  };
  // 1. Warm, overlapping. (a) The cached closest face and apex (four points) certify the answer with one
  // support query when the face is still the closest of their tetrahedron and still on M's boundary. (b) Else
  // EPA continues from the whole cached polytope if it is still a convex inner polytope.
  if (warm && cache->feature_kind == CommonPlaneFeature::kOverlapping) {
    int ia[4], ib[4];
    if (load_warm_face(*cache, a, b, ia, ib)) {
      const cp::EpaResult er = cp::epa_warm_face(pair, ia, ib);
      st.epa_iterations = er.iterations;
      if (er.outcome == cp::EpaOutcome::kConverged) {
        conclude(er, CommonPlanePath::kWarmFace);
        polytope_unchanged = true;
      }
    }
    if (!done && load_polytope(*cache, a, b, poly) && cp::epa_refresh(pair, poly)) {
      const cp::EpaResult er = cp::epa_run(pair, poly, max_it);
      st.epa_iterations += er.iterations;
      if (er.outcome == cp::EpaOutcome::kConverged) {
        conclude(er, CommonPlanePath::kWarmEpa);
        have_polytope = true;
        polytope_unchanged = !er.expanded && er.face == 0;
      }
    }
  }
  // 2. GJK (warm from the cached simplex when the pair was separated).
  cp::GjkResult gr;
  if (!done) {
    cp::Simplex start;
    if (warm && cache->feature_kind == CommonPlaneFeature::kSeparated) {
      start.count = 0;
      for (int k = 0; k < cache->simplex_count && k < 4; ++k) {
        const int ia = cache->simplex_a[static_cast<std::size_t>(k)], ib = cache->simplex_b[static_cast<std::size_t>(k)];
        if (ia < 0 || ia >= a.vertex_count() || ib < 0 || ib >= b.vertex_count()) {
          start.count = 0;
          break;
        }
        start.pts[start.count++] = {Vec3::Zero(), ia, ib};
      }
    }
    const bool warm_gjk = start.count > 0;
    gr = cp::gjk_distance(pair, start, max_it);
    st.gjk_iterations = gr.iterations;
    if (gr.outcome == cp::GjkOutcome::kSeparated) {
      const double d = gr.v.norm();
      n = gr.v / d;
      gap = d;
      done = true;
      separated = true;
      last_simplex = gr.simplex;
      st.path = warm_gjk ? CommonPlanePath::kWarmGjk : CommonPlanePath::kGjk;
    } else if (gr.outcome == cp::GjkOutcome::kOverlap || gr.outcome == cp::GjkOutcome::kTouching) {
      if (cp::epa_init_from_simplex(pair, gr.simplex, poly)) {
        const cp::EpaResult er = cp::epa_run(pair, poly, max_it);
        st.epa_iterations = er.iterations;
        if (er.outcome == cp::EpaOutcome::kConverged) {
          conclude(er, CommonPlanePath::kGjkEpa);
          have_polytope = true;
        }
      }
    }
  }
  // 3. Fallbacks: exact and slow.
  if (!done) {
    const cp::PlaneResult sat = cp::sat_exhaustive(pair);
    if (sat.gap <= contact_tol::kTouching * pair.scale) {
      n = sat.normal;
      gap = sat.gap;
      st.path = CommonPlanePath::kFallbackSat;
    } else {
      const cp::PlaneResult dist = cp::distance_exhaustive(pair);
      n = dist.normal;
      gap = dist.gap;
      separated = true;
      st.path = CommonPlanePath::kFallbackDistance;
    }
    done = true;
  }

  res.status = ContactStatus::kOk;
  res.gap = gap;
  res.normal = ra * n;
  res.iterations = st.gjk_iterations + st.epa_iterations;
  if (options.manifold) {
    cp::FaceHint ha, hb;
    if (cache != nullptr && cache->valid && options.warm_start) {
      ha.vertex = cache->manifold_vertex_a;
      hb.vertex = cache->manifold_vertex_b;
      ha.count = std::min(cache->manifold_faces_a_count, cp::FaceHint::kMax);
      hb.count = std::min(cache->manifold_faces_b_count, cp::FaceHint::kMax);
      for (int k = 0; k < ha.count; ++k) ha.face[k] = cache->manifold_faces_a[static_cast<std::size_t>(k)];
      for (int k = 0; k < hb.count; ++k) hb.face[k] = cache->manifold_faces_b[static_cast<std::size_t>(k)];
    }
    const cp::Manifold m = cp::build_manifold(pair, n, gap, options.manifold_tolerance * pair.scale,
                                              cache != nullptr ? &ha : nullptr, cache != nullptr ? &hb : nullptr);
    if (cache != nullptr) {
      cache->manifold_vertex_a = ha.vertex;
      cache->manifold_vertex_b = hb.vertex;
      cache->manifold_faces_a_count = ha.count;
      cache->manifold_faces_b_count = hb.count;
      for (int k = 0; k < ha.count; ++k) cache->manifold_faces_a[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(ha.face[k]);
      for (int k = 0; k < hb.count; ++k) cache->manifold_faces_b[static_cast<std::size_t>(k)] = static_cast<std::int16_t>(hb.face[k]);
    }
    res.type = m.type;
    for (int k = 0; k < m.count; ++k) res.add_point(ra * m.pts[k].x + pose_a.translation, m.pts[k].gap);
  }
  st.support_calls = pair.support_calls;

  if (cache != nullptr) {
    cache->valid = true;
    cache->normal_in_a = n;
    cache->feature_a = pair.hint_a;
    cache->feature_b = pair.hint_b;
    if (polytope_unchanged) {
      // Same vertices and topology as stored: nothing to rewrite.
    } else if (separated) {
      cache->polytope_vertices = 0;
      cache->polytope_faces = 0;
      cache->feature_kind = CommonPlaneFeature::kSeparated;
      // The fallback has no simplex: restart GJK from the two supports along the normal.
      if (last_simplex.count == 0) {
        last_simplex.count = 1;
        last_simplex.pts[0] = pair.support(-n);
      }
      cache->simplex_count = last_simplex.count;
      for (int k = 0; k < last_simplex.count; ++k) {
        cache->simplex_a[static_cast<std::size_t>(k)] = last_simplex.pts[k].ia;
        cache->simplex_b[static_cast<std::size_t>(k)] = last_simplex.pts[k].ib;
      }
    } else if (have_polytope) {
      cache->simplex_count = 0;
      store_polytope(poly, closest_face, *cache);
    } else {
      cache->simplex_count = 0;
      cache->polytope_vertices = 0;
      cache->polytope_faces = 0;
      cache->feature_kind = CommonPlaneFeature::kPolytopeTooLarge;
    }
  }
  if (stats) *stats = st;
  return res;
}

}  // namespace crush
