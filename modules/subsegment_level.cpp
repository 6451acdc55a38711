#include "sharpmesh/modules/subsegment_level.hpp"

namespace sharpmesh {

namespace {

// A companion end segment is split only when it is longer than the common distance by
// more than this relative margin (after Step 1a all end segments at an input vertex have
// the same length up to rounding, so they are all split).
constexpr double kCommonLengthSlack = 1e-9;

// Parameter of the point at distance d from Plc-vertex endpoint q_mesh of segment s.
double parameter_at_distance(const MeshStore& store, Index s, Index q_mesh, double d) {
  const PlcSegment& seg = store.plc().segment(s);
  const double len = (store.plc().point(seg.b) - store.plc().point(seg.a)).norm();
  return q_mesh == store.segment_start(s) ? d / len : 1.0 - d / len;
}

// Whether feature f is part of the enclosing box (a corner, an edge or a face of it).
bool on_box(const Plc& plc, FeatureRef f) {
  switch (f.dim) {
    case FeatureDim::vertex: return plc.is_box_vertex(f.id);
    case FeatureDim::segment: return plc.segment(f.id).box;
    case FeatureDim::face: return plc.face(f.id).box;
    case FeatureDim::volume: return false;
  }
  return false;
}

}  // namespace

SubsegmentLevel::SubsegmentLevel(SubsegmentLevelOptions options)
    : options_(options),
      queue_(Before{options.ties == TieOrder::descending}) {}

void SubsegmentLevel::push(const MeshStore& store, const Subsegment& s, const Encroachment* known) {
  if (!options_.refine_box_segments && store.plc().segment(s.segment).box) return;
  Entry e{store.length(s), s.segment, store.parameter(s.segment, s.a), s.a, s.b, {}};
  if (!options_.recheck_on_pop) {
    e.why = known ? *known : explain(store, s);
    if (e.why.reason == Reason::none) return;
  }
  queue_.push(e);
}

void SubsegmentLevel::initialize(const MeshStore& store) {
  queue_ = std::priority_queue<Entry, std::vector<Entry>, Before>(
      Before{options_.ties == TieOrder::descending});
  witness_splits_ = balance_splits_ = common_points_ = stale_ = 0;
  for (Index s = 0; s < store.plc().num_segments(); ++s) {
    if (store.segment_start(s) == kNoIndex) continue;
    store.subsegments(s, scratch_);
    for (const Subsegment& sub : scratch_) push(store, sub);
  }
}

bool SubsegmentLevel::is_witness(const MeshStore& store, Index p, const Subsegment& s) const {
  if (!options_.box_witnesses && on_box(store.plc(), store.vertex(p).owner)) return false;
  if (options_.fs1_scope == WitnessScope::subsegment) {
    if (store.is_fs1_witness(p, s)) return true;
  } else {
    const FeatureRef o = store.vertex(p).owner;
    if ((o.dim == FeatureDim::vertex || o.dim == FeatureDim::segment) &&
        store.plc().disjoint(o, {FeatureDim::segment, s.segment}))
      return true;
  }
  return options_.witnesses == WitnessRule::fs1_or_lfs && store.is_lfs_witness(p, s);
}

Index SubsegmentLevel::witness_at(const MeshStore& store, Index q, const Subsegment& s,
                                  double len2) const {
  const Vec3 pq = store.point(q);
  store.neighbors(q, neighbors_);
  for (Index p : neighbors_) {
    if (p == s.a || p == s.b) continue;
    if (closer((store.point(p) - pq).squaredNorm(), len2) && is_witness(store, p, s)) return p;
  }
  return kNoIndex;
}

SubsegmentLevel::Encroachment SubsegmentLevel::explain(const MeshStore& store,
                                                       const Subsegment& s) const {
  const Vec3 pa = store.point(s.a), pb = store.point(s.b);
  const double len2 = (pb - pa).squaredNorm();
  if (options_.witness_endpoints == WitnessEndpoints::either) {
    for (Index q : {s.a, s.b})
      if (const Index p = witness_at(store, q, s, len2); p != kNoIndex)
        return {Reason::witness, q, p};
  } else {
    const Index pa_w = witness_at(store, s.a, s, len2);
    if (pa_w != kNoIndex && witness_at(store, s.b, s, len2) != kNoIndex)
      return {Reason::witness, s.a, pa_w};
  }
  if (options_.end_segment_balance && !store.is_end(s)) {
    const Index before = store.prev_on_segment(s.segment, s.a);
    const Index after = store.next_on_segment(s.segment, s.b);
    if (store.is_plc_vertex(before) && (pa - store.point(before)).squaredNorm() < len2)
      return {Reason::balance, s.a, before};
    if (store.is_plc_vertex(after) && (store.point(after) - pb).squaredNorm() < len2)
      return {Reason::balance, s.b, after};
  }
  return {};
}

Refinement SubsegmentLevel::split(const MeshStore& store, const Subsegment& s) const {
  Refinement r;
  const double ta = store.parameter(s.segment, s.a), tb = store.parameter(s.segment, s.b);
  r.points.push_back(PointRequest::on_segment(s.segment, 0.5 * (ta + tb), VertexKind::steiner, s.a));
  if (!options_.common_end_length) return r;
  const double d = 0.5 * store.length(s);
  for (Index q : {s.a, s.b}) {
    if (!store.is_plc_vertex(q)) continue;
    const Index pv = store.vertex(q).owner.id;
    for (Index other : store.plc().segments_at(pv)) {
      if (other == s.segment) continue;
      const Subsegment e = store.end_subsegment(other, pv);
      if (!(store.length(e) > d * (1 + kCommonLengthSlack))) continue;
      const double t = parameter_at_distance(store, other, q, d);
      r.points.push_back(PointRequest::on_segment(other, t, VertexKind::steiner, e.a));
    }
  }
  return r;
}

std::optional<Refinement> SubsegmentLevel::next(const MeshStore& store) {
  while (!queue_.empty()) {
    const Entry e = queue_.top();
    queue_.pop();
    const Subsegment s{e.segment, e.a, e.b};
    if (!store.is_subsegment(s)) {
      ++stale_;
      continue;
    }
    const Encroachment why = options_.recheck_on_pop ? explain(store, s) : e.why;
    if (why.reason == Reason::none) {
      ++stale_;
      continue;
    }
    last_ = e;
    last_.why = why;
    (why.reason == Reason::witness ? witness_splits_ : balance_splits_) += 1;
    if (observer_) observer_(store, s, why);
    Refinement r = split(store, s);
    common_points_ += r.points.size() - 1;
    return r;
  }
  return std::nullopt;
}

void SubsegmentLevel::defer() { queue_.push(last_); }

void SubsegmentLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  // The subsegments at the new vertex v (new ones, or with an endpoint whose
  // neighbourhood is all new) are queued for a full check on pop. A subsegment at a new
  // neighbour u can only have become encroached through v itself (u gained v as a
  // neighbour; lost neighbours never encroach), so it is queued only when v witnesses it
  // with |v - u| < |s| -- which keeps vertices of high degree (a hub with many segments)
  // from flooding the queue.
  const Index v = insertion.vertex;
  scratch_.clear();
  store.subsegments_at(v, scratch_);
  for (const Subsegment& s : scratch_) push(store, s);
  const Vec3 pv = store.point(v);
  for (Index u : insertion.new_neighbors) {
    scratch_.clear();
    store.subsegments_at(u, scratch_);
    const double d2 = (store.point(u) - pv).squaredNorm();
    for (const Subsegment& s : scratch_) {
      if (s.a == v || s.b == v) continue;  // queued above
      const double len2 = (store.point(s.b) - store.point(s.a)).squaredNorm();
      if (!closer(d2, len2) || !is_witness(store, v, s)) continue;
      if (options_.witness_endpoints == WitnessEndpoints::either) {
        const Encroachment why{Reason::witness, u, v};
        push(store, s, &why);
      } else {
        push(store, s);  // the other endpoint needs a witness too: decided in full
      }
    }
  }
}

void SubsegmentLevel::report(StageReport& report) const {
  report.add_counter("witness splits", witness_splits_);
  report.add_counter("balance splits", balance_splits_);
  report.add_counter("common-length points", common_points_);
  report.add_counter("stale pops", stale_);
}

}  // namespace sharpmesh
