// `sharpmesh-bench stage-variants`: Step 1b under the readings of the paper's text that
// SubsegmentLevelOptions can express (docs/results.md, "Step 1b: which subsegments are
// split"). For each variant: Steps 0 and 1a as in the default pipeline, then 1b with
// that variant's level; one JSON line with the vertex counts, 1b's counters, a profile
// of 1b's splits (by reason, by the witness's feature, and whether the witness belongs
// to the subsegment's own connected component of the input -- one wheel of the
// multiwheel -- or to another one or to the box), and, with --lemma4, Lemma 4 checked by
// brute force: |s| <= sqrt(2) fs_1(s) for every subsegment, fs_1 over all input features
// (Definition 3; an implementation independent of the store's witness tests).
#include "tools/bench/stage_variants.hpp"

#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/modules/pipeline.hpp"
#include "sharpmesh/modules/refinement_stage.hpp"
#include "sharpmesh/modules/subsegment_level.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"
#include "sharpmesh/stages/stage1a_groom.hpp"
#include "sharpmesh/stages/stage1b_fs1.hpp"
#include "tools/bench/json.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <numeric>
#include <stdexcept>

namespace sharpmesh::bench {

namespace {

// The variants, by name. Each changes one thing of the default (stage1b_level_options()).
const std::vector<std::pair<std::string, std::string>>& variant_list() {
  static const std::vector<std::pair<std::string, std::string>> v = {
      {"default", "Definition 3 as written, balance, common end length (the default)"},
      {"no-common-length", "without the common end length rule (ours, for the collar)"},
      {"no-balance", "without End Segment Balance"},
      {"both-endpoints", "a witness neighbour at both endpoints of s (paper: either)"},
      {"non-strict", "|p - q| <= |s| instead of <"},
      {"no-recheck", "encroachment decided when queued, not re-checked when popped"},
      {"ties-descending", "equal lengths: larger segment id and position first"},
      {"no-box-witnesses", "points on the box never witness"},
      {"box-not-feature", "box points never witness and box subsegments are not refined"},
      {"input-segment-scope", "witness feature disjoint from s's whole input segment"},
      {"fs1-or-lfs", "1-fs or lfs witnesses (Step 2b's rule)"},
      {"paper-literal",
       "no common length, box not a feature, no re-check (every paper-admitted choice that "
       "refines more, together)"},
  };
  return v;
}

SubsegmentLevelOptions variant_options(const std::string& name) {
  SubsegmentLevelOptions o = stage1b_level_options();
  if (name == "default") return o;
  if (name == "no-common-length") o.common_end_length = false;
  else if (name == "no-balance") o.end_segment_balance = false;
  else if (name == "both-endpoints") o.witness_endpoints = WitnessEndpoints::both;
  else if (name == "non-strict") o.strict_distance = false;
  else if (name == "no-recheck") o.recheck_on_pop = false;
  else if (name == "ties-descending") o.ties = TieOrder::descending;
  else if (name == "no-box-witnesses") o.box_witnesses = false;
  else if (name == "box-not-feature") o.box_witnesses = o.refine_box_segments = false;
  else if (name == "input-segment-scope") o.fs1_scope = WitnessScope::input_segment;
  else if (name == "fs1-or-lfs") o.witnesses = WitnessRule::fs1_or_lfs;
  else if (name == "paper-literal") {
    o.common_end_length = false;
    o.box_witnesses = o.refine_box_segments = false;
    o.recheck_on_pop = false;
  } else {
    throw std::invalid_argument("unknown variant " + name);
  }
  return o;
}

// Connected components of the input's 1-skeleton (a wheel each, for the multiwheel);
// the box's vertices form their own component(s).
std::vector<Index> components(const Plc& plc) {
  std::vector<Index> parent(plc.num_points());
  std::iota(parent.begin(), parent.end(), Index{0});
  auto find = [&](Index x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (Index s = 0; s < plc.num_segments(); ++s)
    parent[find(plc.segment(s).a)] = find(plc.segment(s).b);
  std::vector<Index> out(plc.num_points());
  for (Index v = 0; v < plc.num_points(); ++v) out[v] = find(v);
  return out;
}

// --- Lemma 4 by brute force -----------------------------------------------------------

double point_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((x - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return (x - (a + t * d)).norm();
}

// Minimum over t in [0, 1] of a convex function (golden section, endpoints included).
template <class F>
double minimize(F&& f) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double lo = 0, hi = 1, x1 = hi - g, x2 = g, f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 80; ++i) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(0.0), f(1.0)});
}

struct Lemma4 {
  std::size_t subsegments = 0, violations = 0, box_violations = 0;  // box: on box edges
  double worst = 0;
};

// fs_1 of every subsegment: for a non-end subsegment the 1-mesh feature size (distance to
// the nearest input vertex or segment other than its own segment); for an end segment
// the 1-local feature size (smallest ball centred on s touching two disjoint input
// features of dimension <= 1).
Lemma4 check_lemma4(const MeshStore& store) {
  const Plc& plc = store.plc();
  struct F {
    Index va, vb;  // Plc vertices (equal for a vertex feature)
    bool segment;
    Index id;
  };
  std::vector<F> features;
  for (Index v = 0; v < plc.num_points(); ++v) features.push_back({v, v, false, v});
  for (Index s = 0; s < plc.num_segments(); ++s)
    features.push_back({plc.segment(s).a, plc.segment(s).b, true, s});
  auto dist_to = [&](const Vec3& x, const F& f) {
    return point_segment(x, plc.point(f.va), plc.point(f.vb));
  };
  auto disjoint = [](const F& f, const F& g) {
    if (f.segment == g.segment && f.id == g.id) return false;
    return f.va != g.va && f.va != g.vb && f.vb != g.va && f.vb != g.vb;
  };
  Lemma4 out;
  std::vector<Subsegment> subs;
  std::vector<double> lower(features.size());
  for (Index seg = 0; seg < plc.num_segments(); ++seg) {
    store.subsegments(seg, subs);
    const F self{plc.segment(seg).a, plc.segment(seg).b, true, seg};
    for (const Subsegment& s : subs) {
      const Vec3 p = store.point(s.a), q = store.point(s.b), m = 0.5 * (p + q);
      const double half = 0.5 * (q - p).norm();
      auto exact = [&](const F& f) {
        return minimize([&](double t) { return dist_to(p + t * (q - p), f); });
      };
      for (std::size_t i = 0; i < features.size(); ++i)
        lower[i] = std::max(0.0, dist_to(m, features[i]) - half);
      double best = std::numeric_limits<double>::infinity();
      if (!store.is_end(s)) {
        for (std::size_t i = 0; i < features.size(); ++i)
          if (!(features[i].segment && features[i].id == seg) && lower[i] < best)
            best = std::min(best, exact(features[i]));
      } else {
        for (std::size_t i = 0; i < features.size(); ++i)
          if (disjoint(self, features[i]) && lower[i] < best)
            best = std::min(best, exact(features[i]));
        std::vector<std::size_t> near;
        for (std::size_t i = 0; i < features.size(); ++i)
          if (lower[i] < best && !(features[i].segment && features[i].id == seg)) near.push_back(i);
        for (std::size_t x = 0; x < near.size(); ++x)
          for (std::size_t y = x + 1; y < near.size(); ++y) {
            const F &f = features[near[x]], &g = features[near[y]];
            if (std::max(lower[near[x]], lower[near[y]]) >= best || !disjoint(f, g)) continue;
            best = std::min(best, minimize([&](double t) {
                              const Vec3 xt = p + t * (q - p);
                              return std::max(dist_to(xt, f), dist_to(xt, g));
                            }));
          }
      }
      const double ratio = store.length(s) / best;
      ++out.subsegments;
      out.worst = std::max(out.worst, ratio);
      if (ratio > std::sqrt(2.0) * (1 + 1e-9)) {
        ++out.violations;
        if (plc.segment(seg).box) ++out.box_violations;
      }
    }
  }
  return out;
}

// --- One variant ----------------------------------------------------------------------

std::string run_variant(const Plc& plc_in, const std::string& name, const StageVariantsOptions& opt) {
  const SubsegmentLevelOptions lo = variant_options(name);
  PipelineOptions po;
  po.log_progress = false;
  po.threads = opt.threads;
  po.max_vertices = opt.max_vertices;
  Pipeline pipeline(plc_in, po);
  const Plc& plc = pipeline.store().plc();
  const std::vector<Index> comp = components(plc);

  std::map<std::string, std::uint64_t> profile;
  auto level = std::make_unique<SubsegmentLevel>(lo);
  level->set_split_observer([&](const MeshStore& store, const Subsegment& s,
                                const SubsegmentLevel::Encroachment& why) {
    const bool box_seg = plc.segment(s.segment).box;
    const std::string where = std::string(box_seg ? "box " : "input ") +
                              (store.is_end(s) ? "end" : "non-end");
    ++profile["split " + where];
    if (why.reason == SubsegmentLevel::Reason::balance) {
      ++profile["balance"];
      return;
    }
    const FeatureRef o = store.vertex(why.witness).owner;
    const bool box_w = (o.dim == FeatureDim::vertex && plc.is_box_vertex(o.id)) ||
                       (o.dim == FeatureDim::segment && plc.segment(o.id).box);
    std::string kind = o.dim == FeatureDim::vertex ? "input vertex" : "segment point";
    if (box_w) kind = o.dim == FeatureDim::vertex ? "box corner" : "box segment point";
    ++profile["witness: " + kind];
    if (!box_w && !box_seg) {
      const Index wv = o.dim == FeatureDim::vertex ? o.id : plc.segment(o.id).a;
      const bool same = comp[wv] == comp[plc.segment(s.segment).a];
      ++profile[same ? "witness in the same component" : "witness in another component"];
      if (same && o.dim == FeatureDim::vertex) {
        // An input vertex of s's own segment (its far end) or another vertex of the wheel.
        const PlcSegment& S = plc.segment(s.segment);
        ++profile[o.id == S.a || o.id == S.b ? "  vertex of s's own segment"
                                             : "  other vertex of the component"];
      }
    }
  });
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::move(level));
  pipeline.add(make_stage0()).add(make_stage1a());
  pipeline.add(std::make_unique<RefinementStage>("1b", std::move(levels)));
  pipeline.run();

  JsonObject j;
  j.add("bench", "stage-variants").add("variant", name).add("description", [&] {
    for (const auto& [n, d] : variant_list())
      if (n == name) return d;
    return std::string();
  }());
  JsonObject stages;
  for (const StageReport& r : pipeline.reports()) stages.add(r.stage, r.vertices);
  j.add("vertices", stages);
  const StageReport& r1b = pipeline.reports().back();
  j.add("inserted_1b", r1b.inserted).add("seconds_1b", r1b.seconds);
  JsonObject counters;
  for (const auto& [k, v] : r1b.counters) counters.add(k, v);
  j.add("counters_1b", counters);
  JsonObject prof;
  for (const auto& [k, v] : profile) prof.add(k, v);
  j.add("splits_1b", prof);
  if (opt.components) {
    // Per connected component of the input: its segments, the length of its shortest and
    // longest segment, and the points inside its segments after 1b (1a put 2 on each).
    const MeshStore& store = pipeline.store();
    std::map<Index, std::array<double, 4>> per;  // segments, shortest, longest, points
    for (Index s = 0; s < plc.num_segments(); ++s) {
      if (plc.segment(s).box) continue;
      auto [it, fresh] = per.try_emplace(comp[plc.segment(s).a],
                                         std::array<double, 4>{0, std::numeric_limits<double>::infinity(), 0, 0});
      std::array<double, 4>& c = it->second;
      const double len = (plc.point(plc.segment(s).b) - plc.point(plc.segment(s).a)).norm();
      c[0] += 1;
      c[1] = std::min(c[1], len);
      c[2] = std::max(c[2], len);
      c[3] += static_cast<double>(store.num_interior_vertices(s));
    }
    std::string rows = "[";
    for (const auto& [id, c] : per) {
      if (rows.size() > 1) rows += ",";
      rows += "[" + std::to_string(static_cast<long long>(c[0])) + "," + json_double(c[1]) + "," +
              json_double(c[2]) + "," + std::to_string(static_cast<long long>(c[3])) + "]";
    }
    j.add_raw("components", rows + "]");
  }
  if (opt.lemma4) {
    const Lemma4 l = check_lemma4(pipeline.store());
    JsonObject lj;
    lj.add("subsegments", l.subsegments)
        .add("violations", l.violations)
        .add("on_box_edges", l.box_violations)
        .add("worst_ratio", l.worst);
    j.add("lemma4", lj);
  }
  return j.str();
}

// A wheel without base: `spokes` unit-radius rectangular spokes, 360/spokes degrees
// apart, on the hub segment (0,0,0)-(0,0,hub) (the paper's wheel, with the hub length
// free: the multiwheel's wheels have hub / radius between 0.5 and 1.1).
PlcInput wheel(int spokes, double hub) {
  PlcInput in;
  in.source = "wheel(" + std::to_string(spokes) + " spokes, hub " + json_double(hub) + ")";
  in.points = {{0, 0, 0}, {0, 0, hub}};
  for (int i = 0; i < spokes; ++i) {
    const double a = 2 * std::numbers::pi * i / spokes;
    in.points.push_back({std::cos(a), std::sin(a), 0});
    in.points.push_back({std::cos(a), std::sin(a), hub});
  }
  for (int i = 0; i < spokes; ++i) {
    const std::uint32_t o0 = 2 + 2 * static_cast<std::uint32_t>(i), o1 = o0 + 1;
    in.facets.push_back({{{0, o0, o1, 1}}, {}, i + 1, 0});
  }
  return in;
}

}  // namespace

int run_stage_variants(const StageVariantsOptions& options) {
  Plc::Options po;
  po.box_margin = options.box_margin;
  const Plc plc = Plc::build(
      options.input.empty() ? wheel(options.wheel, options.hub) : read_input(options.input), po);
  std::vector<std::string> names = options.variants;
  if (names.empty())
    for (const auto& [n, d] : variant_list()) names.push_back(n);
  for (const std::string& n : names) {
    const std::string line = run_variant(plc, n, options);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  }
  return 0;
}

void add_stage_variants_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<StageVariantsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "stage-variants",
      "Step 1b under the readings of the paper's text (one JSON line per variant)");
  auto* input = cmd->add_option("input", opts->input, "input PLC (any format sharpmesh reads)")
                    ->check(CLI::ExistingFile);
  auto* wheel = cmd->add_option("--wheel", opts->wheel,
                                "instead of an input: a wheel of K unit-radius spokes, no base")
                    ->check(CLI::Range(1, 1000));
  cmd->add_option("--hub", opts->hub, "--wheel: hub length (spoke radius 1)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  input->excludes(wheel);
  wheel->excludes(input);
  std::vector<std::string> names;
  for (const auto& [n, d] : variant_list()) names.push_back(n);
  cmd->add_option("--variant", opts->variants, "variants to run (default: all)")
      ->check(CLI::IsMember(names));
  cmd->add_option("--box-margin", opts->box_margin, "enclosing box margin (relative)")
      ->capture_default_str();
  cmd->add_option("--threads", opts->threads, "worker threads (0: all cores)")->capture_default_str();
  cmd->add_option("--max-vertices", opts->max_vertices, "vertex limit")->capture_default_str();
  cmd->add_flag("--lemma4", opts->lemma4, "check Lemma 4 by brute force after 1b");
  cmd->add_flag("--components", opts->components,
                "per connected component of the input: [segments, shortest, longest segment, points "
                "inside its segments after 1b (1a's two per segment included)]");
  cmd->callback([opts, &exit_code] {
    if (opts->input.empty() && opts->wheel == 0)
      throw CLI::RequiredError("input or --wheel");
    exit_code = run_stage_variants(*opts);
  });
}

}  // namespace sharpmesh::bench
