#include "tools/bench/mesh_command.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "tools/bench/child_process.hpp"
#include "tools/bench/command_common.hpp"
#include "tools/bench/json.hpp"
#include "tools/bench/stats.hpp"
#include "tools/bench/table_format.hpp"
#include "tools/bench/timed_run.hpp"
#include "tools/bench/tool_check.hpp"

namespace sharpmesh::bench {

namespace {

namespace fs = std::filesystem;

// ---- the box-wrapped .poly for TetGen ----

std::string fmt17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Writes the converted PLC (`sharpmesh convert`'s .poly: node list with its own points,
// facet list, holes, regions) with sharpmesh's enclosing box added: the input's bounding
// box enlarged by margin x its longest side on every side, its 8 corners as nodes and
// its 6 sides as facets. The volume holes and regions are left out: sharpmesh keeps
// every tet of the box (without --drop-exterior), and so must TetGen.
// Returns an empty string if the file is not in that form.
std::string wrap_in_box(const std::string& poly_text, double margin_factor) {
  const auto lines = poly_lines(poly_text);
  if (lines.empty()) return "";
  std::size_t li = 0;
  const long n = std::stol(lines[li][0]);
  const long attrs = lines[li].size() > 2 ? std::stol(lines[li][2]) : 0;
  const long marks = lines[li].size() > 3 ? std::stol(lines[li][3]) : 0;
  if (n <= 0 || lines[li].size() < 2 || lines[li][1] != "3") return "";
  ++li;
  std::array<double, 3> lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  std::ostringstream out;
  out << "# sharpmesh-bench: the PLC with sharpmesh's enclosing box added (8 nodes, 6 facets)\n";
  out << (n + 8) << " 3 0 0\n";
  std::string first_index;
  for (long i = 0; i < n; ++i, ++li) {
    if (li >= lines.size() || lines[li].size() < 4) return "";
    if (i == 0) first_index = lines[li][0];
    out << lines[li][0] << ' ' << lines[li][1] << ' ' << lines[li][2] << ' ' << lines[li][3] << '\n';
    for (int c = 0; c < 3; ++c) {
      const double v = std::stod(lines[li][1 + c]);
      lo[c] = std::min(lo[c], v);
      hi[c] = std::max(hi[c], v);
    }
  }
  (void)attrs;
  (void)marks;
  const long base = first_index == "0" ? 0 : 1;
  double longest = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(longest > 0)) longest = 1;
  const double m = margin_factor * longest;
  std::array<double, 3> blo{}, bhi{};
  for (int c = 0; c < 3; ++c) {
    blo[c] = lo[c] - m;
    bhi[c] = hi[c] + m;
    if (!(blo[c] < lo[c])) blo[c] = std::nextafter(lo[c], -HUGE_VAL);
    if (!(bhi[c] > hi[c])) bhi[c] = std::nextafter(hi[c], HUGE_VAL);
  }
  // Corner k: bit 0 -> x, bit 1 -> y, bit 2 -> z.
  for (int k = 0; k < 8; ++k)
    out << (base + n + k) << ' ' << fmt17((k & 1) ? bhi[0] : blo[0]) << ' '
        << fmt17((k & 2) ? bhi[1] : blo[1]) << ' ' << fmt17((k & 4) ? bhi[2] : blo[2]) << '\n';
  if (li >= lines.size()) return "";
  const long f = std::stol(lines[li][0]);
  const bool facet_marks = lines[li].size() > 1 && lines[li][1] != "0";
  ++li;
  out << (f + 6) << " 1\n";
  long max_marker = 0;
  for (long i = 0; i < f; ++i) {
    if (li >= lines.size()) return "";
    const auto& head = lines[li++];
    const long polys = std::stol(head[0]);
    const long holes = head.size() > 1 ? std::stol(head[1]) : 0;
    const long marker = facet_marks && head.size() > 2 ? std::stol(head[2]) : i + 1;
    max_marker = std::max(max_marker, marker);
    out << polys << ' ' << holes << ' ' << marker << '\n';
    for (long p = 0; p < polys + holes; ++p, ++li) {
      if (li >= lines.size()) return "";
      for (std::size_t t = 0; t < lines[li].size(); ++t) out << (t ? " " : "") << lines[li][t];
      out << '\n';
    }
  }
  const long c0 = base + n;
  const std::array<std::array<int, 4>, 6> sides{{{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                                 {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}}};
  for (std::size_t s = 0; s < sides.size(); ++s) {
    out << "1 0 " << (max_marker + 1 + static_cast<long>(s)) << "\n4";
    for (int k : sides[s]) out << ' ' << (c0 + k);
    out << '\n';
  }
  out << "0\n0\n";
  return out.str();
}

// ---- one run of one engine ----

struct EngineRow {
  std::string input, engine;
  double kappa = 0;
  std::string terminated = "error";  // yes / timeout / error / refused
  std::string error;
  TimedRun run;
  double vertices = kUnknown, tets = kUnknown;
  double step3_vertices = kUnknown, step3_seconds = kUnknown, step3_rate = kUnknown;
  std::string rate_source;
  double worst_ratio = kUnknown;
  std::string worst_ratio_source;
  CheckOutcome check;
  double rate_vs_tetgen = kUnknown;
};

void run_check(EngineRow& row, const MeshBenchOptions& o, const std::string& tool, const std::string& poly,
               const std::string& prefix, const std::string& log) {
  row.check = run_tool_check(tool, poly, prefix, row.kappa, log, o.timeout);
}

JsonObject row_json(const EngineRow& r) {
  JsonObject j;
  j.add("bench", "mesh").add("input", r.input).add("kappa", r.kappa).add("engine", r.engine);
  j.add("terminated", r.terminated).add("exit_code", r.run.exit_code);
  if (!r.error.empty()) j.add("error", r.error);
  j.add("wall_seconds", r.run.wall_seconds).add("peak_mb", r.run.peak_mb);
  j.add("vertices", r.vertices).add("tets", r.tets);
  j.add("step3_vertices", r.step3_vertices).add("step3_seconds", r.step3_seconds);
  j.add("step3_vertices_per_s", r.step3_rate).add("step3_rate_source", r.rate_source);
  j.add("worst_ratio", r.worst_ratio).add("worst_ratio_source", r.worst_ratio_source);
  JsonObject c;
  c.add("terminated", r.check.terminated);
  add_check_verdicts(c, r.check);
  c.add("worst_ratio", r.check.worst_ratio);
  j.add("check", c);
  if (r.engine == "sharpmesh") j.add("step3_rate_vs_tetgen", r.rate_vs_tetgen);
  return j;
}

void print_table(const std::vector<EngineRow>& rows) {
  std::printf("\n| input | kappa | engine | terminated | wall s | peak MB | vertices | tets | Step-3 vertices/s | worst ratio | non-Delaunay triangles (cospherical) | check |\n");
  std::printf("| --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n");
  for (const auto& r : rows) {
    std::string verdict = r.check.valid ? (*r.check.valid ? "pass" : "FAIL") : r.check.terminated;
    std::string nd = cell(r.check.non_delaunay, 0);
    if (std::isfinite(r.check.cospherical)) nd += " (" + cell(r.check.cospherical, 0) + ")";
    std::string rate = cell(r.step3_rate, 0);
    if (r.engine == "sharpmesh" && std::isfinite(r.rate_vs_tetgen)) rate += " (" + cell(r.rate_vs_tetgen, 2) + "x)";
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", r.input.c_str(),
                short_number(r.kappa).c_str(), r.engine.c_str(), r.terminated.c_str(), cell(r.run.wall_seconds, 2).c_str(),
                cell(r.run.peak_mb, 0).c_str(), cell(r.vertices, 0).c_str(), cell(r.tets, 0).c_str(), rate.c_str(),
                cell(r.worst_ratio, 3).c_str(), nd.c_str(), verdict.c_str());
  }
  std::fflush(stdout);
}

std::vector<fs::path> corpus_inputs(const MeshBenchOptions& o) {
  std::vector<fs::path> inputs;
  const fs::path root(o.corpus);
  const auto take = [&](const fs::path& dir, const std::vector<std::string>& exts) {
    const auto found = files_with_extensions(dir, exts);
    inputs.insert(inputs.end(), found.begin(), found.end());
  };
  take(root / "generated", {".poly"});
  take(root / "real", kRealExtensions);
  if (o.files.empty()) return inputs;
  std::vector<fs::path> chosen;
  for (const auto& p : inputs) {
    const std::string rel = fs::relative(p, root).string();
    for (const auto& f : o.files)
      if (f == rel || f == p.filename().string()) chosen.push_back(p);
  }
  return chosen;
}

}  // namespace

int run_mesh_bench(const MeshBenchOptions& o, const char* argv0) {
  const auto found_tool = sharpmesh_executable(o.tool, argv0, "mesh");
  if (!found_tool) return 2;
  const std::string& tool = *found_tool;
  std::optional<std::string> tetgen;
  if (!o.no_tetgen) {
    tetgen = tetgen_executable(o.tetgen);
    if (!tetgen) std::fprintf(stderr, "sharpmesh-bench mesh: %s not found: TetGen rows are errors\n", o.tetgen.c_str());
  }
  const auto inputs = corpus_inputs(o);
  if (inputs.empty()) {
    std::fprintf(stderr, "sharpmesh-bench mesh: no inputs in %s\n", o.corpus.c_str());
    return 2;
  }
  std::unique_ptr<TempDir> tmp;
  const std::string work = work_directory(o.work, tmp);
  JsonLines json_lines(o.json);
  std::vector<EngineRow> rows;
  const auto emit = [&](const EngineRow& r) {
    json_lines.write(row_json(r));
    rows.push_back(r);
  };

  for (const auto& in : inputs) {
    const std::string rel = fs::relative(in, fs::path(o.corpus)).string();
    std::string stem = rel;
    std::replace(stem.begin(), stem.end(), '/', '_');
    std::replace(stem.begin(), stem.end(), '.', '_');
    const std::string base = work + "/" + stem;
    const std::string poly = base + ".poly";
    const TimedRun conv = run_timed({tool, "-q", "convert", in.string(), "-o", poly}, base + ".convert.log", o.timeout);
    if (terminated_of(conv) != "yes") {
      EngineRow r;
      r.input = rel;
      r.engine = "convert";
      r.run = conv;
      r.terminated = conv.timed_out ? "timeout" : "refused";
      r.error = last_line(slurp(base + ".convert.log"));
      emit(r);
      continue;
    }
    const std::string wrapped = wrap_in_box(slurp(poly), o.box_margin);
    for (double kappa : o.kappas) {
      const std::string ks = short_number(kappa);
      const std::string kb = base + ".k" + ks;
      // sharpmesh
      EngineRow sm;
      sm.input = rel;
      sm.kappa = kappa;
      sm.engine = "sharpmesh";
      sm.run = run_timed({tool, "-q", "mesh", poly, "-o", kb + ".sm", "--kappa", ks, "--box-margin",
                          short_number(o.box_margin), "--stats", kb + ".sm.json"},
                         kb + ".sm.log", o.timeout);
      sm.terminated = terminated_of(sm.run);
      if (sm.terminated == "error") sm.error = last_line(slurp(kb + ".sm.log"));
      const std::string stats = sm.run.timed_out ? "" : slurp(kb + ".sm.json");
      if (!stats.empty()) {
        sm.vertices = json_number_in(stats, "written", "vertices");
        sm.tets = json_number_in(stats, "written", "tets");
        const auto s2c = json_stage_block(stats, "2c");
        const auto s3 = json_stage_block(stats, "3");
        if (s2c && s3) {
          sm.step3_vertices = json_number(*s3, "vertices").value_or(kUnknown) - json_number(*s2c, "vertices").value_or(kUnknown);
          sm.step3_seconds = json_number(*s3, "seconds").value_or(kUnknown);
          sm.step3_rate = ratio(sm.step3_vertices, sm.step3_seconds);
          sm.rate_source = "stats: (vertices after 3 - after 2c) / Step 3 wall seconds";
        }
        sm.worst_ratio = json_number_in(stats, "theorem4", "worst_ratio_not_near_collar");
        sm.worst_ratio_source = "stats theorem4.worst_ratio_not_near_collar";
      }
      if (fs::exists(kb + ".sm.node") && fs::exists(kb + ".sm.ele"))
        run_check(sm, o, tool, poly, kb + ".sm", kb + ".sm.check.log");

      // TetGen on the box-wrapped copy
      EngineRow tg;
      tg.input = rel;
      tg.kappa = kappa;
      tg.engine = "tetgen";
      if (!tetgen) {
        tg.error = "tetgen not available";
      } else if (wrapped.empty()) {
        tg.error = "could not wrap the converted .poly in the box";
      } else {
        const std::string tpoly = kb + ".tg.poly";
        {
          std::ofstream f(tpoly);
          f << wrapped;
        }
        tg.run = run_timed({*tetgen, "-pq" + ks + "V", tpoly}, kb + ".tg.log", o.timeout);
        tg.terminated = terminated_of(tg.run);
        const std::string out_prefix = kb + ".tg.1";
        const std::string log = slurp(kb + ".tg.log");
        if (tg.terminated == "error") tg.error = last_line(log);
        if (tg.terminated == "yes") {
          tg.vertices = header_count(out_prefix + ".node");
          tg.tets = header_count(out_prefix + ".ele");
          // Vertices TetGen's refinement added: the "Added N" lines between
          // "Refining mesh..." and "Refinement seconds:".
          const auto rb = log.find("Refining mesh...");
          const auto re = log.find("Refinement seconds:");
          if (rb != std::string::npos && re != std::string::npos && re > rb) {
            double added = 0;
            for (auto p = log.find("Added ", rb); p != std::string::npos && p < re; p = log.find("Added ", p + 1))
              added += std::strtod(log.c_str() + p + 6, nullptr);
            tg.step3_vertices = added;
            tg.step3_seconds = std::strtod(log.c_str() + re + 19, nullptr);
            tg.step3_rate = ratio(tg.step3_vertices, tg.step3_seconds);
            tg.rate_source = "tetgen -V: 'Added N' of its refinement / its 'Refinement seconds' (clock(): CPU)";
          } else {
            const double n0 = header_count(tpoly);
            tg.step3_vertices = tg.vertices - n0;
            tg.step3_seconds = tg.run.wall_seconds;
            tg.step3_rate = ratio(tg.step3_vertices, tg.step3_seconds);
            tg.rate_source = "(output vertices - input vertices) / total wall seconds";
          }
          run_check(tg, o, tool, poly, out_prefix, kb + ".tg.check.log");
          tg.worst_ratio = tg.check.worst_ratio;
          tg.worst_ratio_source = "sharpmesh check quality.worst_ratio (all tets)";
        }
      }
      if (sm.terminated == "yes" && tg.terminated == "yes") sm.rate_vs_tetgen = ratio(sm.step3_rate, tg.step3_rate);
      emit(sm);
      if (!o.no_tetgen) emit(tg);
    }
  }
  print_table(rows);
  return 0;
}

void add_mesh_command(CLI::App& app, const char* argv0, int& exit_code) {
  auto opts = std::make_shared<MeshBenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "mesh",
      "sharpmesh mesh vs tetgen -pq<kappa> on every corpus input (same PLC, same box), both "
      "checked by sharpmesh check: one JSON line per (input, kappa, engine), then a table");
  cmd->add_option("corpus", opts->corpus, "corpus directory (generated/*.poly, real/*)")->required()->check(CLI::ExistingDirectory);
  cmd->add_option("--kappa", opts->kappas, "radius-edge bounds, comma-separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--timeout", opts->timeout, "seconds per child process; killed after")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--files", opts->files, "only these inputs (file names or corpus-relative paths), comma-separated")->delimiter(',');
  cmd->add_option("--tool", opts->tool, "the sharpmesh executable (default: beside sharpmesh-bench)");
  cmd->add_option("--tetgen", opts->tetgen, "the TetGen executable")->capture_default_str();
  cmd->add_flag("--no-tetgen", opts->no_tetgen, "run sharpmesh only");
  cmd->add_option("--json", opts->json, "also write the JSON lines to this file");
  cmd->add_option("--work", opts->work, "keep every output in this directory (default: a temporary one, removed)");
  cmd->add_option("--box-margin", opts->box_margin, "the enclosing box's margin (sharpmesh's --box-margin; TetGen gets the same box)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->callback([opts, argv0, &exit_code] { exit_code = run_mesh_bench(*opts, argv0); });
}

}  // namespace sharpmesh::bench
