#include "sharpmesh/modules/mesh_store.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace sharpmesh {

namespace {

std::string describe_point(const Vec3& p) {
  std::ostringstream os;
  os.precision(17);
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

std::string describe_owner(FeatureRef f) {
  switch (f.dim) {
    case FeatureDim::vertex: return "input vertex " + std::to_string(f.id);
    case FeatureDim::segment: return "segment " + std::to_string(f.id);
    case FeatureDim::face: return "face " + std::to_string(f.id);
    case FeatureDim::volume: return "the volume";
  }
  return "?";
}

// describe_owner with the feature's source line, for messages about the input.
std::string describe_owner(const Plc& plc, FeatureRef f) {
  std::string s = describe_owner(f);
  int line = 0;
  if (f.dim == FeatureDim::segment && f.id < plc.num_segments()) {
    if (plc.segment(f.id).box) return s + " (a box edge)";
    line = plc.segment(f.id).line;
  } else if (f.dim == FeatureDim::face && f.id < plc.num_faces()) {
    if (plc.face(f.id).box) return s + " (a box face)";
    line = plc.face(f.id).line;
  }
  return line > 0 ? s + " (line " + std::to_string(line) + ")" : s;
}

std::string limit_message(const std::string& stage, std::size_t limit, std::size_t vertices,
                          std::size_t requested) {
  std::ostringstream os;
  os << "stage " << (stage.empty() ? std::string("(none)") : stage) << ": vertex limit of "
     << limit << " vertices reached (the mesh has " << vertices << " vertices and the stage "
     << "asked to insert " << requested << " more); the mesh is left as it was before this "
     << "insertion. Raise the limit (--max-vertices) if the input really needs more.";
  return os.str();
}

}  // namespace

std::string_view to_string(VertexKind kind) {
  switch (kind) {
    case VertexKind::input: return "input";
    case VertexKind::box: return "box";
    case VertexKind::steiner: return "steiner";
    case VertexKind::collar: return "collar";
  }
  return "?";
}

VertexLimitError::VertexLimitError(std::string stage, std::size_t limit, std::size_t vertices,
                                   std::size_t requested)
    : MeshingError(limit_message(stage, limit, vertices, requested)),
      stage_(std::move(stage)),
      limit_(limit) {}

PointRequest PointRequest::plc_vertex(Index v) {
  PointRequest r;
  r.owner = {FeatureDim::vertex, v};
  return r;
}
PointRequest PointRequest::on_segment(Index segment, double t, VertexKind kind, Index hint) {
  PointRequest r;
  r.owner = {FeatureDim::segment, segment};
  r.t = t;
  r.kind = kind;
  r.hint = hint;
  return r;
}
PointRequest PointRequest::on_face(Index face, const Vec3& p, VertexKind kind, Index hint) {
  PointRequest r;
  r.owner = {FeatureDim::face, face};
  r.point = p;
  r.kind = kind;
  r.hint = hint;
  return r;
}
PointRequest PointRequest::in_volume(const Vec3& p, VertexKind kind, Index hint) {
  PointRequest r;
  r.owner = {FeatureDim::volume, kNoIndex};
  r.point = p;
  r.kind = kind;
  r.hint = hint;
  return r;
}

MeshStore::MeshStore(Plc plc)
    : plc_(std::move(plc)),
      plc_to_mesh_(plc_.num_points(), kNoIndex),
      chains_(plc_.num_segments()),
      faces_(plc_.num_faces()) {}

void MeshStore::begin_stage(std::string_view name) {
  if (stage_names_.size() >= 256)
    throw std::length_error("MeshStore: more than 255 stages");
  stage_names_.emplace_back(name);
  current_stage_ = static_cast<std::uint8_t>(stage_names_.size() - 1);
}

void MeshStore::check_limit(std::size_t adding) const {
  if (vertex_limit_ != 0 && num_alive_vertices() + adding > vertex_limit_)
    throw VertexLimitError(std::string(current_stage()), vertex_limit_, num_alive_vertices(), adding);
}

Vec3 MeshStore::request_point(const PointRequest& r) const {
  switch (r.owner.dim) {
    case FeatureDim::vertex: return plc_.point(r.owner.id);
    case FeatureDim::segment: {
      const PlcSegment& seg = plc_.segment(r.owner.id);
      const Vec3& a = plc_.point(seg.a);
      const Vec3& b = plc_.point(seg.b);
      return a + r.t * (b - a);
    }
    case FeatureDim::face:
    case FeatureDim::volume: return r.point;
  }
  return r.point;
}

void MeshStore::check_request(const PointRequest& r) const {
  switch (r.owner.dim) {
    case FeatureDim::vertex:
      if (r.owner.id >= plc_.num_points())
        throw std::invalid_argument("MeshStore: no Plc vertex " + std::to_string(r.owner.id));
      if (plc_to_mesh_[r.owner.id] != kNoIndex)
        throw std::logic_error("MeshStore: Plc vertex " + std::to_string(r.owner.id) +
                               " inserted twice");
      break;
    case FeatureDim::segment: {
      if (r.owner.id >= plc_.num_segments())
        throw std::invalid_argument("MeshStore: no segment " + std::to_string(r.owner.id));
      const PlcSegment& seg = plc_.segment(r.owner.id);
      if (plc_to_mesh_[seg.a] == kNoIndex || plc_to_mesh_[seg.b] == kNoIndex)
        throw std::logic_error("MeshStore: point on segment " + std::to_string(r.owner.id) +
                               " before its endpoints were inserted");
      if (!(r.t > 0 && r.t < 1))
        throw MeshingError("cannot place a point on segment " + std::to_string(r.owner.id) +
                           " at parameter " + std::to_string(r.t) + " (outside (0, 1))");
      break;
    }
    case FeatureDim::face:
      if (r.owner.id >= plc_.num_faces())
        throw std::invalid_argument("MeshStore: no face " + std::to_string(r.owner.id));
      [[fallthrough]];
    case FeatureDim::volume:
      if (!r.point.allFinite())
        throw MeshingError("cannot insert the non-finite point " + describe_point(r.point) +
                           " in " + describe_owner(r.owner));
      break;
  }
}

MeshStore::SegmentSlot MeshStore::find_slot(Index s, double t, Index hint) const {
  Index cur = segment_start(s);
  if (hint != kNoIndex && parameter(s, hint) <= t) cur = hint;
  for (;;) {
    const Index nxt = next_on_segment(s, cur);
    if (nxt == kNoIndex) return {cur, kNoIndex};  // t >= 1: rejected by check_slot
    if (parameter(s, nxt) >= t) return {cur, nxt};
    cur = nxt;
  }
}

void MeshStore::check_slot(Index s, double t, const Vec3& p, const SegmentSlot& slot) const {
  // Only a point that rounds onto its neighbour is the limit of double precision; a bad
  // parameter is the caller's mistake.
  auto fail = [&](const std::string& why, bool precision = false) {
    std::ostringstream os;
    os.precision(17);
    os << "cannot split " << describe_owner(plc_, {FeatureDim::segment, s}) << " at parameter "
       << t << ", point " << describe_point(plc_.to_input(p)) << ": " << why;
    if (precision) throw PrecisionError(os.str());
    throw MeshingError(os.str());
  };
  if (slot.next == kNoIndex) fail("no chain vertex after it");
  const double t0 = parameter(s, slot.prev), t1 = parameter(s, slot.next);
  if (!(t0 < t && t < t1))
    fail("it does not lie strictly between its chain neighbours (parameters " +
         std::to_string(t0) + " and " + std::to_string(t1) + ")");
  if (p == point(slot.prev) || p == point(slot.next))
    fail("it rounds onto a chain neighbour (the subsegment is too short to split in double "
         "precision)",
         true);
}

void MeshStore::record(Index v, const PointRequest& r) {
  if (records_.size() <= v) records_.resize(static_cast<std::size_t>(v) + 1);
  VertexRecord& rec = records_[v];
  rec.owner = r.owner;
  rec.stage = current_stage_;
  rec.t = 0;
  switch (r.owner.dim) {
    case FeatureDim::vertex:
      rec.kind = plc_.is_box_vertex(r.owner.id) ? VertexKind::box : VertexKind::input;
      plc_to_mesh_[r.owner.id] = v;
      break;
    case FeatureDim::segment:
      rec.kind = r.kind;
      rec.t = r.t;
      break;
    case FeatureDim::face:
      rec.kind = r.kind;
      faces_[r.owner.id].vertices.push_back(v);
      if (r.kind == VertexKind::collar) faces_[r.owner.id].collar_vertices.push_back(v);
      break;
    case FeatureDim::volume: rec.kind = r.kind; break;
  }
}

void MeshStore::link(Index s, Index v, const SegmentSlot& slot) {
  if (chain_prev_.size() < records_.size()) {
    chain_prev_.resize(records_.size(), kNoIndex);
    chain_next_.resize(records_.size(), kNoIndex);
  }
  Chain& c = chains_[s];
  const bool prev_is_start = slot.prev == segment_start(s);
  const bool next_is_end = slot.next == segment_end(s);
  chain_prev_[v] = prev_is_start ? kNoIndex : slot.prev;
  chain_next_[v] = next_is_end ? kNoIndex : slot.next;
  if (prev_is_start) c.first = v; else chain_next_[slot.prev] = v;
  if (next_is_end) c.last = v; else chain_prev_[slot.next] = v;
  ++c.count;
}

Insertion MeshStore::insert(const PointRequest& r) { return insert_impl(r, nullptr); }

Insertion MeshStore::insert(const PointRequest& r, const Delaunay3::ConflictRegion& region) {
  return insert_impl(r, &region);
}

Insertion MeshStore::insert_impl(const PointRequest& r, const Delaunay3::ConflictRegion* region) {
  check_request(r);
  check_limit(1);
  const Vec3 p = request_point(r);
  SegmentSlot slot;
  Index hint = r.hint;
  if (r.owner.dim == FeatureDim::segment) {
    slot = find_slot(r.owner.id, r.t, r.hint);
    check_slot(r.owner.id, r.t, p, slot);
    hint = slot.prev;
  }
  Insertion out;
  std::vector<Delaunay3::VertexId> nb;
  const auto res =
      region != nullptr
          ? delaunay_.insert(p, *region, &nb)
          : delaunay_.insert(
                p, hint == kNoIndex ? Delaunay3::kNoVertex : static_cast<Delaunay3::VertexId>(hint),
                &nb);
  if (!res.inserted)
    throw PrecisionError("cannot insert " + describe_point(plc_.to_input(p)) + " on " +
                         describe_owner(plc_, r.owner) +
                       ": it equals vertex " + std::to_string(res.vertex) + " (on " +
                       describe_owner(plc_, records_[res.vertex].owner) + ")");
  out.vertex = res.vertex;
  record(out.vertex, r);
  if (r.owner.dim == FeatureDim::segment) link(r.owner.id, out.vertex, slot);
  face_meshes_.clear_created();
  update_face_meshes(out.vertex);
  out.new_neighbors.assign(nb.begin(), nb.end());
  return out;
}

std::vector<Index> MeshStore::insert_batch(std::span<const PointRequest> requests) {
  // Plc vertices go first, as a batch of their own, so that segment points of the same
  // batch may have them as endpoints (Step 0: the box corners and the edge midpoints).
  const auto is_vertex = [](const PointRequest& r) { return r.owner.dim == FeatureDim::vertex; };
  const std::size_t num_plc_vertices =
      static_cast<std::size_t>(std::count_if(requests.begin(), requests.end(), is_vertex));
  if (num_plc_vertices != 0 && num_plc_vertices != requests.size()) {
    check_limit(requests.size());
    std::vector<PointRequest> vertices, others;
    std::vector<std::size_t> vertex_pos, other_pos;
    for (std::size_t i = 0; i < requests.size(); ++i) {
      (is_vertex(requests[i]) ? vertices : others).push_back(requests[i]);
      (is_vertex(requests[i]) ? vertex_pos : other_pos).push_back(i);
    }
    std::vector<Index> ids(requests.size());
    const std::vector<Index> vid = insert_batch(vertices);
    for (std::size_t k = 0; k < vid.size(); ++k) ids[vertex_pos[k]] = vid[k];
    const std::vector<Index> oid = insert_batch(others);
    for (std::size_t k = 0; k < oid.size(); ++k) ids[other_pos[k]] = oid[k];
    return ids;
  }
  for (const PointRequest& r : requests) check_request(r);
  check_limit(requests.size());

  // Plc vertices requested twice within the batch.
  {
    std::vector<Index> pv;
    for (const PointRequest& r : requests)
      if (r.owner.dim == FeatureDim::vertex) pv.push_back(r.owner.id);
    std::sort(pv.begin(), pv.end());
    if (std::adjacent_find(pv.begin(), pv.end()) != pv.end())
      throw std::logic_error("MeshStore: a Plc vertex requested twice in one batch");
  }

  std::vector<Vec3> pts(requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i) pts[i] = request_point(requests[i]);

  // Segment points: their places in the chains, in (segment, t) order, all checked
  // before anything is inserted.
  std::vector<std::size_t> on_seg;
  for (std::size_t i = 0; i < requests.size(); ++i)
    if (requests[i].owner.dim == FeatureDim::segment) on_seg.push_back(i);
  std::sort(on_seg.begin(), on_seg.end(), [&](std::size_t x, std::size_t y) {
    const PointRequest &a = requests[x], &b = requests[y];
    if (a.owner.id != b.owner.id) return a.owner.id < b.owner.id;
    if (a.t != b.t) return a.t < b.t;
    return x < y;
  });
  std::vector<SegmentSlot> slots(on_seg.size());
  for (std::size_t k = 0; k < on_seg.size(); ++k) {
    const PointRequest& r = requests[on_seg[k]];
    const Index s = r.owner.id;
    const bool same_segment_as_previous = k > 0 && requests[on_seg[k - 1]].owner.id == s;
    slots[k] = find_slot(s, r.t, same_segment_as_previous ? slots[k - 1].prev : r.hint);
    check_slot(s, r.t, pts[on_seg[k]], slots[k]);
    if (same_segment_as_previous && slots[k].prev == slots[k - 1].prev) {
      // Two new points in the same subsegment: they must be ordered and distinct.
      const PointRequest& q = requests[on_seg[k - 1]];
      if (!(q.t < r.t) || pts[on_seg[k - 1]] == pts[on_seg[k]])
        throw PrecisionError("cannot split " + describe_owner(plc_, {FeatureDim::segment, s}) +
                             " at parameters " + std::to_string(q.t) + " and " +
                             std::to_string(r.t) + ": equal, or equal after rounding");
    }
  }

  std::vector<Delaunay3::VertexId> vertex_of;
  const std::size_t dups_before = delaunay_.num_duplicates();
  const std::size_t n_before = delaunay_.num_vertices();
  delaunay_.insert(std::span<const Vec3>(pts), &vertex_of);
  std::vector<Index> ids(vertex_of.begin(), vertex_of.end());

  // Records of the new vertices. A duplicate maps to an older vertex (or to the vertex of
  // an earlier request of the batch): it is not recorded.
  std::vector<char> fresh(requests.size(), 0);
  records_.resize(delaunay_.num_vertices());
  std::vector<char> owned(records_.size() - n_before, 0);
  std::vector<std::size_t> duplicates;
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const Index v = ids[i];
    if (v >= n_before && !owned[v - n_before]) {
      owned[v - n_before] = 1;
      fresh[i] = 1;
      record(v, requests[i]);
    } else {
      duplicates.push_back(i);
    }
  }
  // Link the chains in (segment, t) order; each point after the previous one of its
  // segment (or in its own slot).
  for (std::size_t k = 0; k < on_seg.size(); ++k) {
    const std::size_t i = on_seg[k];
    if (!fresh[i]) continue;
    const Index s = requests[i].owner.id;
    SegmentSlot slot = find_slot(s, requests[i].t,
                                 k > 0 && requests[on_seg[k - 1]].owner.id == s && fresh[on_seg[k - 1]]
                                     ? ids[on_seg[k - 1]]
                                     : slots[k].prev);
    link(s, ids[i], slot);
  }
  if (chain_prev_.size() < records_.size()) {
    chain_prev_.resize(records_.size(), kNoIndex);
    chain_next_.resize(records_.size(), kNoIndex);
  }
  face_meshes_.clear_created();
  update_face_meshes(static_cast<Index>(n_before));
  if (!duplicates.empty() || delaunay_.num_duplicates() != dups_before) {
    const std::size_t i = duplicates.empty() ? 0 : duplicates.front();
    throw PrecisionError("cannot insert " + describe_point(plc_.to_input(pts[i])) + " on " +
                       describe_owner(plc_, requests[i].owner) + ": it equals vertex " +
                       std::to_string(ids[i]) + " (" + std::to_string(duplicates.size()) +
                       " duplicate point(s) in the batch were not inserted)");
  }
  return ids;
}

void MeshStore::update_face_meshes(Index first) {
  for (Index v = first; v < records_.size(); ++v) {
    if (records_[v].owner.dim == FeatureDim::vertex) {
      ++plc_vertices_inserted_;
      continue;
    }
    if (face_meshes_.built()) face_meshes_.inserted(*this, v);
  }
  if (!face_meshes_.built() && plc_vertices_inserted_ == plc_.num_points()) face_meshes_.build(*this);
}

void MeshStore::prospective_neighbors(const Vec3& p, std::vector<Index>& out, Index hint) const {
  Delaunay3::ConflictRegion region;
  delaunay_.conflict_region(
      p, hint == kNoIndex ? Delaunay3::kNoVertex : static_cast<Delaunay3::VertexId>(hint), region);
  out.assign(region.vertices.begin(), region.vertices.end());
}

double MeshStore::current_feature_size(Index v) const {
  thread_local std::vector<Delaunay3::VertexId> nb;
  delaunay_.neighbors(v, nb);
  const Vec3 p = point(v);
  double best = std::numeric_limits<double>::infinity();
  for (auto u : nb) best = std::min(best, (point(u) - p).squaredNorm());
  return std::sqrt(best);
}

Index MeshStore::next_on_segment(Index s, Index v) const {
  const Chain& c = chains_[s];
  if (v == segment_end(s)) return kNoIndex;
  if (v == segment_start(s)) return c.first != kNoIndex ? c.first : segment_end(s);
  const Index n = chain_next_[v];
  return n != kNoIndex ? n : segment_end(s);
}

Index MeshStore::prev_on_segment(Index s, Index v) const {
  const Chain& c = chains_[s];
  if (v == segment_start(s)) return kNoIndex;
  if (v == segment_end(s)) return c.last != kNoIndex ? c.last : segment_start(s);
  const Index p = chain_prev_[v];
  return p != kNoIndex ? p : segment_start(s);
}

double MeshStore::parameter(Index s, Index v) const {
  if (v == segment_start(s)) return 0.0;
  if (v == segment_end(s)) return 1.0;
  return records_[v].t;
}

void MeshStore::subsegments(Index s, std::vector<Subsegment>& out) const {
  out.clear();
  Index cur = segment_start(s);
  if (cur == kNoIndex) return;
  for (Index nxt = next_on_segment(s, cur); nxt != kNoIndex; cur = nxt, nxt = next_on_segment(s, cur))
    out.push_back({s, cur, nxt});
}

void MeshStore::subsegments_at(Index v, std::vector<Subsegment>& out) const {
  const VertexRecord& r = records_[v];
  if (r.owner.dim == FeatureDim::segment) {
    const Index s = r.owner.id;
    out.push_back({s, prev_on_segment(s, v), v});
    out.push_back({s, v, next_on_segment(s, v)});
  } else if (r.owner.dim == FeatureDim::vertex) {
    for (Index s : plc_.segments_at(r.owner.id)) out.push_back(end_subsegment(s, r.owner.id));
  }
}

Subsegment MeshStore::end_subsegment(Index s, Index plc_vertex) const {
  const PlcSegment& seg = plc_.segment(s);
  if (plc_vertex == seg.a) {
    const Index a = segment_start(s);
    return {s, a, next_on_segment(s, a)};
  }
  if (plc_vertex != seg.b)
    throw std::invalid_argument("end_subsegment: vertex " + std::to_string(plc_vertex) +
                                " is not an endpoint of segment " + std::to_string(s));
  const Index b = segment_end(s);
  return {s, prev_on_segment(s, b), b};
}

bool MeshStore::is_fs1_witness(Index p, const Subsegment& s) const {
  const FeatureRef o = records_[p].owner;
  switch (o.dim) {
    case FeatureDim::vertex:
      // An input vertex lies on s only as one of its endpoints.
      return p != s.a && p != s.b;
    case FeatureDim::segment: {
      if (o.id == s.segment) return false;
      // Segments meet only at shared Plc vertices: the owner segment touches s iff it
      // contains a Plc-vertex endpoint of s.
      for (Index e : {s.a, s.b})
        if (is_plc_vertex(e) && !plc_.disjoint(o, records_[e].owner)) return false;
      return true;
    }
    case FeatureDim::face:
    case FeatureDim::volume: return false;
  }
  return false;
}

bool MeshStore::is_lfs_witness(Index p, const Subsegment& s) const {
  const FeatureRef o = records_[p].owner;
  if (o.dim == FeatureDim::volume) return false;
  // A feature containing p is disjoint from G iff p's owner (the smallest) is.
  if (plc_.disjoint(o, {FeatureDim::segment, s.segment})) return true;
  for (Index f : plc_.faces_of_segment(s.segment))
    if (plc_.disjoint(o, {FeatureDim::face, f})) return true;
  return false;
}

// --- Collar ----------------------------------------------------------------------------

void MeshStore::set_collar_placement(std::vector<std::uint8_t> collared_segments,
                                     std::vector<std::uint8_t> collared_vertices) {
  if (collared_segments.size() != plc_.num_segments() ||
      collared_vertices.size() != plc_.num_points())
    throw std::invalid_argument("MeshStore::set_collar_placement: " +
                                std::to_string(collared_segments.size()) + " segment and " +
                                std::to_string(collared_vertices.size()) +
                                " vertex flags for a Plc of " +
                                std::to_string(plc_.num_segments()) + " segments and " +
                                std::to_string(plc_.num_points()) + " vertices");
  collar_.collared_segments_ = std::move(collared_segments);
  collar_.collared_vertices_ = std::move(collared_vertices);
}

Index MeshStore::add_collar_piece(CollarPiece piece) {
  auto bad = [&](const std::string& why) {
    throw std::invalid_argument("MeshStore::add_collar_piece (face " + std::to_string(piece.face) +
                                "): " + why);
  };
  if (piece.face >= plc_.num_faces()) bad("no such face");
  if (!face_meshes_.built()) bad("the face meshes are not built yet");
  if (piece.chain.size() < 2) bad("a chain needs at least 2 vertices");
  for (Index v : piece.chain)
    if (v >= num_vertices() || !face_meshes_.on_face(*this, v, piece.face))
      bad("chain vertex " + std::to_string(v) + " is not a vertex on the face");
  if (piece.kind == CollarPieceKind::strip) {
    if (piece.segment >= plc_.num_segments() || !plc_.face_has_segment(piece.face, piece.segment))
      bad("strip segment " + std::to_string(piece.segment) + " is not a segment of the face");
    if (!is_subsegment({piece.segment, piece.base_a, piece.base_b}))
      bad("strip base " + std::to_string(piece.base_a) + "-" + std::to_string(piece.base_b) +
          " is not a subsegment of segment " + std::to_string(piece.segment));
  } else {
    if (piece.base_a >= num_vertices() || !is_plc_vertex(piece.base_a) ||
        !face_meshes_.on_face(*this, piece.base_a, piece.face))
      bad("sector centre " + std::to_string(piece.base_a) + " is not a Plc vertex of the face");
    if (!(piece.radius > 0) || !std::isfinite(piece.radius)) bad("sector radius must be positive");
  }
  if (piece.disks.empty())
    for (std::size_t i = 0; i + 1 < piece.chain.size(); ++i)
      piece.disks.push_back(diametral_disk(point(piece.chain[i]), point(piece.chain[i + 1])));
  if (piece.disks.size() != piece.chain.size() - 1) bad("one disk per chain edge expected");

  const Index id = collar_.num_pieces();
  if (id >= kCollarConstraintTag) throw std::length_error("MeshStore: too many collar pieces");
  face_meshes_.clear_created();
  for (std::size_t i = 0; i + 1 < piece.chain.size(); ++i)
    face_meshes_.add_collar_constraint(*this, piece.face, piece.chain[i], piece.chain[i + 1],
                                       kCollarConstraintTag | id);
  for (Index v : piece.chain) collar_.index_vertex(v, id);
  collar_.index_vertex(piece.base_a, id);
  if (piece.base_b != kNoIndex) collar_.index_vertex(piece.base_b, id);
  collar_.pieces_.push_back(std::move(piece));
  collar_.index_chain(id, 0);
  return id;
}

Vec3 MeshStore::collar_split_point(const CollarSegmentRef& s) const {
  const CollarPiece& piece = collar_.piece(s.piece);
  const Vec3 x = point(piece.chain[s.edge]), y = point(piece.chain[s.edge + 1]);
  if (piece.kind == CollarPieceKind::strip) return 0.5 * (x + y);
  // The arc midpoint: on the circle about the centre, halfway in angle (the chords span at
  // most 90 degrees, so the bisector of the two radii is well defined).
  const Vec3 q0 = point(piece.base_a);
  const Vec3 dx = (x - q0).normalized(), dy = (y - q0).normalized();
  const Vec3 w = (dx + dy).normalized();
  return q0 + piece.radius * w;
}

Insertion MeshStore::split_collar_segment(const CollarSegmentRef& s) {
  if (s.piece >= collar_.num_pieces() || s.edge + 1 >= collar_.piece(s.piece).chain.size())
    throw std::invalid_argument("MeshStore::split_collar_segment: no collar segment " +
                                std::to_string(s.edge) + " in piece " + std::to_string(s.piece));
  check_limit(1);
  const Index f = collar_.piece(s.piece).face;
  const Vec3 m = collar_split_point(s);
  if (!m.allFinite())
    throw MeshingError("cannot split collar segment " + std::to_string(s.edge) + " of piece " +
                       std::to_string(s.piece) + " in face " + std::to_string(f) +
                       ": its split point is not finite");
  const auto [x, y] = collar_.endpoints(s);
  // The face mesh first: it refuses without modifying anything, and the 3D mesh accepts
  // any point that is not a duplicate (which the face mesh would have refused too, unless
  // the duplicate is a vertex off this face -- then the store is left inconsistent and the
  // meshing fails).
  const Index v = static_cast<Index>(num_vertices());
  face_meshes_.clear_created();
  face_meshes_.split_collar_constraint(*this, f, x, y, m, v);
  std::vector<Delaunay3::VertexId> nb;
  const auto res = delaunay_.insert(m, static_cast<Delaunay3::VertexId>(x), &nb);
  if (!res.inserted || res.vertex != v)
    throw MeshingError("collar split point " + describe_point(m) + " in face " +
                       std::to_string(f) + " equals vertex " + std::to_string(res.vertex) +
                       "; the meshing cannot go on");
  record(v, PointRequest::on_face(f, m, VertexKind::collar));
  CollarPiece& piece = collar_.pieces_[s.piece];
  const CollarDisk parent = piece.disks[s.edge];
  const Vec3 px = point(x), py = point(y);
  piece.chain.insert(piece.chain.begin() + s.edge + 1, v);
  piece.disks[s.edge] = child_disk(parent, px, m);
  piece.disks.insert(piece.disks.begin() + s.edge + 1, child_disk(parent, py, m));
  collar_.index_vertex(v, s.piece);
  collar_.index_chain(s.piece, s.edge + 1);
  Insertion out;
  out.vertex = v;
  out.new_neighbors.assign(nb.begin(), nb.end());
  return out;
}

void MeshStore::discard_face_and_volume_vertices() {
  if (!collar_.empty())
    throw std::logic_error("MeshStore::discard_face_and_volume_vertices: collar pieces exist");
  std::vector<PointRequest> keep;
  std::vector<std::uint8_t> stages;
  keep.reserve(records_.size());
  for (Index v = 0; v < records_.size(); ++v) {
    if (delaunay_.is_removed(v)) continue;
    const VertexRecord& r = records_[v];
    PointRequest q;
    switch (r.owner.dim) {
      case FeatureDim::vertex: q = PointRequest::plc_vertex(r.owner.id); break;
      case FeatureDim::segment: q = PointRequest::on_segment(r.owner.id, r.t, r.kind); break;
      case FeatureDim::face:
        if (r.kind != VertexKind::box) continue;
        q = PointRequest::on_face(r.owner.id, point(v), r.kind);
        break;
      case FeatureDim::volume:
        if (r.kind != VertexKind::box) continue;
        q = PointRequest::in_volume(point(v), r.kind);
        break;
    }
    keep.push_back(q);
    stages.push_back(r.stage);
  }
  MeshStore fresh(plc_);
  fresh.stage_names_ = stage_names_;
  fresh.current_stage_ = current_stage_;
  fresh.vertex_limit_ = 0;  // the kept vertices were admitted already
  fresh.delaunay_.set_options(delaunay_.options());
  const std::vector<Index> ids = fresh.insert_batch(keep);
  for (std::size_t i = 0; i < ids.size(); ++i) fresh.records_[ids[i]].stage = stages[i];
  fresh.vertex_limit_ = vertex_limit_;
  fresh.collar_.collared_segments_ = std::move(collar_.collared_segments_);
  fresh.collar_.collared_vertices_ = std::move(collar_.collared_vertices_);
  *this = std::move(fresh);
}

void MeshStore::check_volume_steiner(Index v, const char* what) const {
  const std::string f = std::string("MeshStore::") + what + ": vertex " + std::to_string(v);
  if (v >= records_.size()) throw std::invalid_argument(f + " out of range");
  if (delaunay_.is_removed(v)) throw std::invalid_argument(f + " was removed");
  const VertexRecord& r = records_[v];
  if (r.owner.dim != FeatureDim::volume || r.kind != VertexKind::steiner)
    throw std::invalid_argument(f + " is not a Steiner vertex of the volume (" +
                                std::string(to_string(r.kind)) + ")");
}

void MeshStore::remove_volume_vertex(Index v) {
  check_volume_steiner(v, "remove_volume_vertex");
  delaunay_.remove(v);
}

void MeshStore::move_volume_vertex(Index v, const Vec3& p) {
  check_volume_steiner(v, "move_volume_vertex");
  delaunay_.move(v, p);
}

void MeshStore::check_invariants() const {
  auto fail = [](const std::string& why) { throw std::logic_error("MeshStore invariant: " + why); };
  if (records_.size() != delaunay_.num_vertices())
    fail(std::to_string(records_.size()) + " vertex records for " +
         std::to_string(delaunay_.num_vertices()) + " mesh vertices");
  std::string why;
  if (!delaunay_.is_valid(&why)) fail("the 3D mesh is not valid: " + why);

  std::vector<std::size_t> on_segment(plc_.num_segments(), 0);
  std::vector<std::size_t> on_face(plc_.num_faces(), 0);
  for (Index v = 0; v < records_.size(); ++v) {
    const VertexRecord& r = records_[v];
    if (r.stage >= stage_names_.size()) fail("vertex " + std::to_string(v) + ": bad stage index");
    switch (r.owner.dim) {
      case FeatureDim::vertex:
        if (r.owner.id >= plc_.num_points() || plc_to_mesh_[r.owner.id] != v)
          fail("vertex " + std::to_string(v) + ": Plc vertex map broken");
        if (point(v) != plc_.point(r.owner.id))
          fail("vertex " + std::to_string(v) + " is not at its Plc vertex");
        break;
      case FeatureDim::segment:
        if (r.owner.id >= plc_.num_segments()) fail("vertex " + std::to_string(v) + ": bad segment");
        ++on_segment[r.owner.id];
        break;
      case FeatureDim::face:
        if (r.owner.id >= plc_.num_faces()) fail("vertex " + std::to_string(v) + ": bad face");
        ++on_face[r.owner.id];
        break;
      case FeatureDim::volume: break;
    }
  }
  for (Index s = 0; s < plc_.num_segments(); ++s) {
    const Index a = segment_start(s), b = segment_end(s);
    if (a == kNoIndex || b == kNoIndex) {
      if (chains_[s].count != 0) fail("segment " + std::to_string(s) + " has points but no endpoints");
      continue;
    }
    std::size_t count = 0;
    double t = 0;
    Index prev = a;
    for (Index cur = next_on_segment(s, a); cur != b; cur = next_on_segment(s, cur)) {
      if (cur == kNoIndex || cur >= records_.size()) fail("segment " + std::to_string(s) + ": broken chain");
      const VertexRecord& r = records_[cur];
      if (r.owner != FeatureRef{FeatureDim::segment, s})
        fail("segment " + std::to_string(s) + ": chain vertex " + std::to_string(cur) +
             " is owned by another feature");
      if (!(r.t > t)) fail("segment " + std::to_string(s) + ": chain not ordered by t");
      if (prev_on_segment(s, cur) != prev) fail("segment " + std::to_string(s) + ": prev link broken");
      t = r.t;
      prev = cur;
      if (++count > on_segment[s]) fail("segment " + std::to_string(s) + ": chain longer than its vertices");
    }
    if (!(t < 1)) fail("segment " + std::to_string(s) + ": parameter reaches 1");
    if (prev_on_segment(s, b) != prev) fail("segment " + std::to_string(s) + ": last link broken");
    if (count != on_segment[s] || count != chains_[s].count)
      fail("segment " + std::to_string(s) + ": " + std::to_string(count) + " chain vertices, " +
           std::to_string(on_segment[s]) + " owned vertices, count " +
           std::to_string(chains_[s].count));
  }
  for (Index f = 0; f < plc_.num_faces(); ++f)
    if (faces_[f].vertices.size() != on_face[f])
      fail("face " + std::to_string(f) + ": vertex list does not match the owners");
  for (Index pi = 0; pi < collar_.num_pieces(); ++pi) {
    const CollarPiece& piece = collar_.piece(pi);
    if (piece.disks.size() + 1 != piece.chain.size())
      fail("collar piece " + std::to_string(pi) + ": disks do not match its chain");
    for (std::size_t i = 0; i < piece.chain.size(); ++i) {
      const Index v = piece.chain[i];
      if (v >= records_.size()) fail("collar piece " + std::to_string(pi) + ": bad vertex");
      const Index at = collar_.chain_position(pi, v);
      if (at == kNoIndex || at > i || piece.chain[at] != v)
        fail("collar piece " + std::to_string(pi) + ": chain position of vertex " +
             std::to_string(v) + " is stale");
      const auto ps = collar_.pieces_of_vertex(v);
      if (!std::binary_search(ps.begin(), ps.end(), pi))
        fail("collar piece " + std::to_string(pi) + ": vertex " + std::to_string(v) +
             " is not indexed");
    }
  }
  face_meshes_.check(*this);
}

}  // namespace sharpmesh
