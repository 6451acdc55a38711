// Angles between adjacent features (definitions in plc.hpp, PlcAngles, and docs/plc.md).
// Measurements, not decisions: computed in floating point from the face triangulations.
// Cost: O(sum over vertices of deg_segments * deg_triangles + sum over segments of
// (faces at the segment)^2).
#include "sharpmesh/modules/detail/plc_builder.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace sharpmesh {
namespace {

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * (180.0 / std::numbers::pi);
}

}  // namespace

void PlcBuilder::compute_angles(Plc& plc) {
  PlcAngles ang;
  const Index nv = plc.num_points(), ns = plc.num_segments(), nf = plc.num_faces();
  ang.per_vertex.assign(nv, 180.0);
  ang.per_segment.assign(ns, 180.0);
  ang.per_face.assign(nf, 180.0);
  const auto lower = [](double& x, double a) { x = std::min(x, a); };
  const auto other = [&](Index s, Index v) {
    const PlcSegment& seg = plc.segments_[s];
    return seg.a == v ? seg.b : seg.a;
  };

  // Segment-segment at each vertex.
  for (Index v = 0; v < nv; ++v) {
    const auto segs = plc.segments_at(v);
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const Vec3 di = plc.points_[other(segs[i], v)] - plc.points_[v];
      for (std::size_t j = i + 1; j < segs.size(); ++j) {
        const Vec3 dj = plc.points_[other(segs[j], v)] - plc.points_[v];
        const double a = angle_deg(di, dj);
        lower(ang.per_vertex[v], a);
        lower(ang.per_segment[segs[i]], a);
        lower(ang.per_segment[segs[j]], a);
        if (!plc.segments_[segs[i]].box && !plc.segments_[segs[j]].box)
          lower(ang.min_segment_segment, a);
      }
    }
  }

  // Face triangles at each vertex: (face, triangle index in face_tris_).
  std::vector<Index> tri_offset(std::size_t(nv) + 1, 0), tri_face(plc.face_tris_.size());
  for (Index f = 0; f < nf; ++f)
    for (Index t = plc.face_tri_offset_[f]; t < plc.face_tri_offset_[f + 1]; ++t) tri_face[t] = f;
  for (const auto& t : plc.face_tris_)
    for (Index v : t) ++tri_offset[v + 1];
  for (Index v = 0; v < nv; ++v) tri_offset[v + 1] += tri_offset[v];
  std::vector<Index> tri_at(tri_offset[nv]);
  {
    std::vector<Index> fill(tri_offset.begin(), tri_offset.end() - 1);
    for (Index t = 0; t < plc.face_tris_.size(); ++t)
      for (Index v : plc.face_tris_[t]) tri_at[fill[v]++] = t;
  }

  // Segment-face: the angle between segment s at v and face f's plane, where the
  // projection of s onto the plane lies in the corner at v of one of f's triangles. The
  // plane is the face's (its normal), not the triangle's: a sliver triangle has no
  // reliable floating-point normal, and for a face off planar within the tolerance the
  // two differ by a negligible angle.
  constexpr double kWedgeSlack = 1e-9;  // relative; boundary directions count as inside
  for (Index v = 0; v < nv; ++v) {
    const Vec3& pv = plc.points_[v];
    for (Index s : plc.segments_at(v)) {
      const Vec3 d = (plc.points_[other(s, v)] - pv).normalized();
      for (Index k = tri_offset[v]; k < tri_offset[v + 1]; ++k) {
        const Index t = tri_at[k], f = tri_face[t];
        if (plc.face_has_segment(f, s)) continue;
        const auto& tri = plc.face_tris_[t];
        const int i = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
        const Vec3 eb = plc.points_[tri[(i + 1) % 3]] - pv, ec = plc.points_[tri[(i + 2) % 3]] - pv;
        const Vec3& n = plc.faces_[f].normal;
        const double h = d.dot(n);
        const Vec3 p = d - h * n;
        const double pn = p.norm();
        double a;
        if (pn <= 1e-12) {
          a = 90.0;
        } else {
          // Outside the corner (beyond rounding): the nearest direction of the face runs
          // along a segment of it at v, a segment-segment angle. Within rounding of an
          // edge of the corner: the angle to that edge (equal to the plane angle when the
          // projection is exactly on it, and never smaller than the true angle).
          const double c1 = eb.cross(p).dot(n), c2 = p.cross(ec).dot(n);
          const double s1 = kWedgeSlack * eb.norm() * pn, s2 = kWedgeSlack * ec.norm() * pn;
          if (c1 < -s1 || c2 < -s2) continue;
          if (c1 < 0)
            a = angle_deg(d, eb);
          else if (c2 < 0)
            a = angle_deg(d, ec);
          else
            a = std::atan2(std::abs(h), pn) * (180.0 / std::numbers::pi);
        }
        lower(ang.per_vertex[v], a);
        lower(ang.per_segment[s], a);
        lower(ang.per_face[f], a);
        if (!plc.segments_[s].box && !plc.faces_[f].box) lower(ang.min_segment_face, a);
      }
    }
  }

  // Face-face: half-planes of the faces at each segment, one per triangle of the face on
  // it: the direction normal x (b - a) for the triangle's edge a -> b in its
  // counterclockwise order (the triangle lies on its left).
  struct HalfPlane {
    Index face;
    Vec3 dir;
  };
  std::vector<std::vector<HalfPlane>> at_segment(ns);
  for (Index f = 0; f < nf; ++f) {
    for (Index t = plc.face_tri_offset_[f]; t < plc.face_tri_offset_[f + 1]; ++t) {
      const auto& tri = plc.face_tris_[t];
      for (int i = 0; i < 3; ++i) {
        const Index a = tri[(i + 1) % 3], b = tri[(i + 2) % 3];
        const Index s = plc.find_segment(a, b);
        if (s == kNoIndex) continue;
        const Vec3 w = plc.faces_[f].normal.cross(plc.points_[b] - plc.points_[a]);
        at_segment[s].push_back({f, w.normalized()});
      }
    }
  }
  for (Index s = 0; s < ns; ++s) {
    const auto& hp = at_segment[s];
    for (std::size_t i = 0; i < hp.size(); ++i) {
      for (std::size_t j = i + 1; j < hp.size(); ++j) {
        if (hp[i].face == hp[j].face) continue;
        const double a = angle_deg(hp[i].dir, hp[j].dir);
        lower(ang.per_segment[s], a);
        lower(ang.per_face[hp[i].face], a);
        lower(ang.per_face[hp[j].face], a);
        lower(ang.per_vertex[plc.segments_[s].a], a);
        lower(ang.per_vertex[plc.segments_[s].b], a);
        if (!plc.faces_[hp[i].face].box && !plc.faces_[hp[j].face].box)
          lower(ang.min_face_face, a);
      }
    }
  }
  plc.angles_ = std::move(ang);
}

}  // namespace sharpmesh
