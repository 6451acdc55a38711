#include "sharpmesh/modules/face_meshes.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sharpmesh {

namespace {

using FT = FaceTriangulation;

const char* status_name(FT::Status s) {
  switch (s) {
    case FT::Status::ok: return "ok";
    case FT::Status::duplicate: return "duplicate point";
    case FT::Status::on_constraint: return "point on another constraint";
    case FT::Status::crossing: return "crossing constraints";
    case FT::Status::vertex_on_segment: return "vertex on the segment";
    case FT::Status::not_a_constraint: return "not a constraint";
    case FT::Status::degenerate: return "degenerate (collinear) face";
  }
  return "?";
}

std::string face_error(const MeshStore& store, Index f, const std::string& what) {
  const PlcFace& face = store.plc().face(f);
  std::string s = "face mesh of face " + std::to_string(f);
  if (face.box) s += " (box face)";
  else if (face.line > 0) s += " (line " + std::to_string(face.line) + ")";
  return s + ": " + what;
}

// A point that rounds onto another or onto a constraint is the input's precision limit
// (PrecisionError, errors.hpp); anything else is a meshing failure.
[[noreturn]] void throw_status(FT::Status status, const std::string& message) {
  if (status == FT::Status::duplicate || status == FT::Status::on_constraint ||
      status == FT::Status::vertex_on_segment)
    throw PrecisionError(message);
  throw MeshingError(message);
}

}  // namespace

void FaceMeshes::build(const MeshStore& store) {
  const Plc& plc = store.plc();
  meshes_.clear();
  meshes_.reserve(plc.num_faces());
  std::vector<Index> ids;
  std::vector<Vec3> pts;
  std::vector<FT::GlobalId> gids;
  std::vector<FT::VertexId> local;
  std::vector<Subsegment> subs;
  for (Index f = 0; f < plc.num_faces(); ++f) {
    const PlcFace& face = plc.face(f);
    FT& ft = meshes_.emplace_back(face.origin, face.u, face.v);
    ids.clear();
    for (Index pv : face.vertices) {
      const Index v = store.mesh_vertex(pv);
      if (v == kNoIndex)
        throw std::logic_error(face_error(store, f, "Plc vertex " + std::to_string(pv) +
                                                        " is not in the 3D mesh yet"));
      ids.push_back(v);
    }
    auto add_chain = [&](Index s) {
      store.subsegments(s, subs);
      for (std::size_t k = 1; k < subs.size(); ++k) ids.push_back(subs[k].a);
    };
    for (Index s : face.boundary_segments) add_chain(s);
    for (Index s : face.interior_segments) add_chain(s);
    for (Index v : store.face_record(f).vertices) ids.push_back(v);
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    pts.resize(ids.size());
    gids.resize(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      pts[i] = store.point(ids[i]);
      gids[i] = static_cast<FT::GlobalId>(ids[i]);
    }
    const std::size_t n = ft.insert_points(pts, gids, &local);
    if (n != ids.size())
      throw PrecisionError(face_error(store, f,
                                    std::to_string(ids.size() - n) +
                                        " vertices coincide in the face's frame (or fall on a "
                                        "constraint) and cannot be triangulated"));
    auto add_constraints = [&](Index s, FT::ConstraintKind kind) {
      store.subsegments(s, subs);
      for (const Subsegment& sub : subs) {
        const auto r = ft.insert_constraint(ft.find_vertex(static_cast<FT::GlobalId>(sub.a)),
                                            ft.find_vertex(static_cast<FT::GlobalId>(sub.b)),
                                            kind, static_cast<std::uint32_t>(s));
        if (r.status != FT::Status::ok || r.chain.size() != 2)
          throw MeshingError(face_error(
              store, f,
              "subsegment " + std::to_string(sub.a) + "-" + std::to_string(sub.b) +
                  " of segment " + std::to_string(s) + " cannot be a constraint in the face's "
                  "frame (" + (r.status == FT::Status::ok ? std::string("a vertex lies on it")
                                                          : status_name(r.status)) + ")"));
      }
    };
    for (Index s : face.boundary_segments) add_constraints(s, FT::ConstraintKind::boundary);
    for (Index s : face.interior_segments) add_constraints(s, FT::ConstraintKind::interior);
    if (!ft.classify())
      throw MeshingError(face_error(store, f, "its boundary loops do not bound a region"));
  }
  built_ = true;
  last_created_.clear();
}

void FaceMeshes::note_created(Index f, const FT::Changes& changes) {
  const FT& ft = meshes_[f];
  for (const auto& h : changes.created)
    if (ft.is_alive(h) && !ft.is_ghost(h.id) && ft.is_inside(h.id))
      last_created_.push_back({f, h});
}

void FaceMeshes::inserted(const MeshStore& store, Index v) {
  if (!built_) return;
  const VertexRecord& rec = store.vertex(v);
  const Vec3 p = store.point(v);
  const auto gid = static_cast<FT::GlobalId>(v);
  switch (rec.owner.dim) {
    case FeatureDim::vertex:
      throw std::logic_error("FaceMeshes: Plc vertex " + std::to_string(rec.owner.id) +
                             " inserted after the face meshes were built");
    case FeatureDim::segment: {
      const Index s = rec.owner.id;
      for (Index f : store.plc().faces_of_segment(s)) {
        FT& ft = meshes_[f];
        // The chain neighbours of v that are already in this face mesh (in a batch, the
        // store's chain already holds the batch's later points).
        Index a = store.prev_on_segment(s, v), b = store.next_on_segment(s, v);
        while (ft.find_vertex(static_cast<FT::GlobalId>(a)) == FT::kNoVertex)
          a = store.prev_on_segment(s, a);
        while (ft.find_vertex(static_cast<FT::GlobalId>(b)) == FT::kNoVertex)
          b = store.next_on_segment(s, b);
        changes_.clear();
        const auto r = ft.split_constraint(ft.find_vertex(static_cast<FT::GlobalId>(a)),
                                           ft.find_vertex(static_cast<FT::GlobalId>(b)), p, gid,
                                           &changes_);
        if (!r.inserted())
          throw_status(r.status, face_error(store, f,
                                        "cannot split subsegment " + std::to_string(a) + "-" +
                                            std::to_string(b) + " of segment " +
                                            std::to_string(s) + " at vertex " +
                                            std::to_string(v) + " (" + status_name(r.status) +
                                            ")"));
        note_created(f, changes_);
      }
      break;
    }
    case FeatureDim::face: {
      const Index f = rec.owner.id;
      FT& ft = meshes_[f];
      changes_.clear();
      const auto r = ft.insert(p, gid, FT::kNoVertex, &changes_);
      if (!r.inserted())
        throw_status(r.status, face_error(store, f,
                                      "cannot insert vertex " + std::to_string(v) + " (" +
                                          status_name(r.status) + ")"));
      note_created(f, changes_);
      break;
    }
    case FeatureDim::volume: break;
  }
}

std::pair<FaceTriangulation::VertexId, FaceTriangulation::VertexId> FaceMeshes::collar_ends(
    const MeshStore& store, Index f, Index a, Index b) const {
  const FT& ft = meshes_[f];
  const FT::VertexId la = ft.find_vertex(static_cast<FT::GlobalId>(a));
  const FT::VertexId lb = ft.find_vertex(static_cast<FT::GlobalId>(b));
  if (la == FT::kNoVertex || lb == FT::kNoVertex)
    throw std::logic_error(face_error(store, f, "collar segment " + std::to_string(a) + "-" +
                                                    std::to_string(b) +
                                                    ": a vertex is not in the face mesh"));
  return {la, lb};
}

void FaceMeshes::add_collar_constraint(const MeshStore& store, Index f, Index a, Index b,
                                       std::uint32_t tag) {
  FT& ft = meshes_[f];
  const auto [la, lb] = collar_ends(store, f, a, b);
  changes_.clear();
  const auto r = ft.insert_constraint(la, lb, FT::ConstraintKind::interior, tag, &changes_);
  if (r.status != FT::Status::ok)
    throw MeshingError(face_error(store, f, "collar segment " + std::to_string(a) + "-" +
                                                std::to_string(b) + " cannot be a constraint (" +
                                                status_name(r.status) + ")"));
  // A vertex exactly on the open segment splits the constraint into a chain: the face mesh
  // is then no longer the collar the store records, so the meshing fails here.
  if (r.chain.size() != 2)
    throw MeshingError(face_error(store, f, "collar segment " + std::to_string(a) + "-" +
                                                std::to_string(b) +
                                                " passes through another vertex"));
  note_created(f, changes_);
}

void FaceMeshes::split_collar_constraint(const MeshStore& store, Index f, Index a, Index b,
                                         const Vec3& p, Index v) {
  FT& ft = meshes_[f];
  const auto [la, lb] = collar_ends(store, f, a, b);
  changes_.clear();
  const auto r = ft.split_constraint(la, lb, p, static_cast<FT::GlobalId>(v), &changes_);
  if (!r.inserted())
    throw MeshingError(face_error(store, f, "cannot split collar segment " + std::to_string(a) +
                                                "-" + std::to_string(b) + " (" +
                                                status_name(r.status) + ")"));
  note_created(f, changes_);
}

void FaceMeshes::faces_of_vertex(const MeshStore& store, Index v, std::vector<Index>& out) const {
  out.clear();
  const FeatureRef o = store.vertex(v).owner;
  switch (o.dim) {
    case FeatureDim::vertex: {
      const auto fs = store.plc().faces_at(o.id);
      out.assign(fs.begin(), fs.end());
      break;
    }
    case FeatureDim::segment: {
      const auto fs = store.plc().faces_of_segment(o.id);
      out.assign(fs.begin(), fs.end());
      break;
    }
    case FeatureDim::face: out.push_back(o.id); break;
    case FeatureDim::volume: break;
  }
}

bool FaceMeshes::on_face(const MeshStore& store, Index v, Index f) const {
  const FeatureRef o = store.vertex(v).owner;
  switch (o.dim) {
    case FeatureDim::vertex: return store.plc().face_has_vertex(f, o.id);
    case FeatureDim::segment: return store.plc().face_has_segment(f, o.id);
    case FeatureDim::face: return o.id == f;
    case FeatureDim::volume: return false;
  }
  return false;
}

void FaceMeshes::triangles_at(const MeshStore& store, Index v,
                              std::vector<FaceTriangleRef>& out) const {
  thread_local std::vector<Index> faces;
  thread_local std::vector<FT::TriangleId> tris;
  faces_of_vertex(store, v, faces);
  for (Index f : faces) {
    const FT& ft = meshes_[f];
    const FT::VertexId lv = ft.find_vertex(static_cast<FT::GlobalId>(v));
    if (lv == FT::kNoVertex) continue;
    ft.incident_triangles(lv, tris);
    for (FT::TriangleId t : tris)
      if (ft.is_inside(t)) out.push_back({f, ft.handle(t)});
  }
}

void FaceMeshes::find_triangles(const MeshStore& store, Index a, Index b, Index c,
                                std::vector<FaceTriangleRef>& out) const {
  thread_local std::vector<Index> faces;
  thread_local std::vector<FT::TriangleId> tris;
  faces_of_vertex(store, a, faces);
  for (Index f : faces) {
    if (!on_face(store, b, f) || !on_face(store, c, f)) continue;
    const FT& ft = meshes_[f];
    const FT::VertexId la = ft.find_vertex(static_cast<FT::GlobalId>(a));
    if (la == FT::kNoVertex) continue;
    const FT::VertexId lb = ft.find_vertex(static_cast<FT::GlobalId>(b));
    const FT::VertexId lc = ft.find_vertex(static_cast<FT::GlobalId>(c));
    if (lb == FT::kNoVertex || lc == FT::kNoVertex) continue;
    ft.incident_triangles(la, tris);
    for (FT::TriangleId t : tris) {
      if (!ft.is_inside(t)) continue;
      const auto v = ft.vertices(t);
      const bool has_b = v[0] == lb || v[1] == lb || v[2] == lb;
      const bool has_c = v[0] == lc || v[1] == lc || v[2] == lc;
      if (has_b && has_c) out.push_back({f, ft.handle(t)});
    }
  }
}

std::array<Index, 3> FaceMeshes::corners(const FaceTriangleRef& t) const {
  const FT& ft = meshes_[t.face];
  const auto v = ft.vertices(t.handle.id);
  return {static_cast<Index>(ft.global_id(v[0])), static_cast<Index>(ft.global_id(v[1])),
          static_cast<Index>(ft.global_id(v[2]))};
}

void FaceMeshes::check(const MeshStore& store) const {
  if (!built_) return;
  const Plc& plc = store.plc();
  if (meshes_.size() != plc.num_faces())
    throw std::logic_error("FaceMeshes: " + std::to_string(meshes_.size()) + " meshes for " +
                           std::to_string(plc.num_faces()) + " faces");
  std::vector<Subsegment> subs;
  for (Index f = 0; f < plc.num_faces(); ++f) {
    const FT& ft = meshes_[f];
    std::string why;
    if (!ft.is_valid(&why)) throw std::logic_error(face_error(store, f, "invalid: " + why));
    if (!ft.is_classified() || !ft.classification_consistent())
      throw std::logic_error(face_error(store, f, "inside/outside classification stale"));
    const PlcFace& face = plc.face(f);
    std::size_t expected_constraints = 0;
    auto check_chain = [&](Index s) {
      store.subsegments(s, subs);
      expected_constraints += subs.size();
      for (const Subsegment& sub : subs) {
        const auto a = ft.find_vertex(static_cast<FT::GlobalId>(sub.a));
        const auto b = ft.find_vertex(static_cast<FT::GlobalId>(sub.b));
        if (a == FT::kNoVertex || b == FT::kNoVertex || !ft.is_constraint(a, b))
          throw std::logic_error(face_error(store, f,
                                            "subsegment " + std::to_string(sub.a) + "-" +
                                                std::to_string(sub.b) + " of segment " +
                                                std::to_string(s) + " is not a constraint"));
      }
    };
    std::vector<Index> segs(face.boundary_segments);
    segs.insert(segs.end(), face.interior_segments.begin(), face.interior_segments.end());
    std::sort(segs.begin(), segs.end());
    segs.erase(std::unique(segs.begin(), segs.end()), segs.end());
    for (Index s : segs) check_chain(s);
    for (const CollarPiece& piece : store.collar().pieces()) {
      if (piece.face != f) continue;
      for (std::size_t i = 0; i + 1 < piece.chain.size(); ++i) {
        const auto a = ft.find_vertex(static_cast<FT::GlobalId>(piece.chain[i]));
        const auto b = ft.find_vertex(static_cast<FT::GlobalId>(piece.chain[i + 1]));
        FT::ConstraintInfo info;
        if (a == FT::kNoVertex || b == FT::kNoVertex || !ft.constraint_info(a, b, info) ||
            (info.tag & kCollarConstraintTag) == 0)
          throw std::logic_error(face_error(store, f,
                                            "collar segment " + std::to_string(piece.chain[i]) +
                                                "-" + std::to_string(piece.chain[i + 1]) +
                                                " is not a collar constraint"));
        ++expected_constraints;
      }
    }
    if (ft.num_constraints() != expected_constraints)
      throw std::logic_error(face_error(store, f,
                                        std::to_string(ft.num_constraints()) +
                                            " constraints, expected " +
                                            std::to_string(expected_constraints)));
    for (Index v : store.face_record(f).vertices)
      if (ft.find_vertex(static_cast<FT::GlobalId>(v)) == FT::kNoVertex)
        throw std::logic_error(face_error(store, f, "vertex " + std::to_string(v) + " missing"));
  }
}

}  // namespace sharpmesh
