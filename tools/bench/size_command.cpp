#include "tools/bench/size_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "sharpmesh/kernels/constructions.hpp"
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

// The children that prepare inputs (gen, convert) and check meshes get at least this many
// seconds, so a short --timeout meant for the meshing runs does not starve them.
constexpr double kMinAuxTimeout = 120;

// Rand & Walkington (IMR 2008), Table 1: vertices of the multiwheel after each step.
struct PaperStep {
  const char* step;   // as printed
  const char* stage;  // our stage name
  double kappa;       // Step 3's kappa, 0 for the others
  double vertices;
};
constexpr std::array<PaperStep, 9> kTable1{{{"0", "0", 0, 1582},
                                            {"1a", "1a", 0, 5850},
                                            {"1b", "1b", 0, 13590},
                                            {"2a", "2a", 0, 26628},
                                            {"2b", "2b", 0, 105781},
                                            {"2c", "2c", 0, 13695},
                                            {"3 (κ=2)", "3", 2, 76522},
                                            {"3 (κ=4)", "3", 4, 54392},
                                            {"3 (κ=8)", "3", 8, 46776}}};

// ---- the shape of a mesh, from its .node/.ele files ----

struct Shape {
  bool computed = false;
  std::string error;  // why not
  double tets = kUnknown;
  double min_dihedral_deg = kUnknown, max_dihedral_deg = kUnknown;
  std::array<double, 3> below{kUnknown, kUnknown, kUnknown};  // tets with a dihedral angle < 1, 5, 10 deg
  double volume_threshold = kUnknown;  // 1e-9 L^3
  double tiny_volume = kUnknown;       // tets with |volume| < volume_threshold
  double worst_ratio = kUnknown;       // the largest finite radius-edge ratio
  double infinite_ratio = kUnknown;    // tets whose radius-edge ratio is infinite (flat)
};
constexpr std::array<double, 3> kDihedralLimits{1, 5, 10};
constexpr double kTinyVolumeFactor = 1e-9;

// Parses the numbers of a TetGen file's non-comment lines into rows of doubles. Each
// line is cut in place (its line end and any '#' become NUL) before strtod reads it, so
// reading is linear in the file's size.
class NumberLines {
 public:
  explicit NumberLines(const std::string& path) : text_(slurp(path)) {}
  bool empty() const { return text_.empty(); }
  // The numbers of the next non-comment, non-blank line; false at the end.
  bool next(std::vector<double>& row) {
    row.clear();
    while (pos_ < text_.size()) {
      char* line = text_.data() + pos_;
      const std::size_t rest = text_.size() - pos_;
      char* end = static_cast<char*>(std::memchr(line, '\n', rest));
      if (!end) end = line + rest;  // text_'s own terminating NUL follows
      *end = '\0';
      if (char* hash = static_cast<char*>(std::memchr(line, '#', static_cast<std::size_t>(end - line)))) *hash = '\0';
      pos_ += static_cast<std::size_t>(end - line) + 1;
      const char* p = line;
      for (;;) {
        char* q = nullptr;
        const double v = std::strtod(p, &q);
        if (q == p) break;
        row.push_back(v);
        p = q;
      }
      if (!row.empty()) return true;
    }
    return false;
  }

 private:
  std::string text_;
  std::size_t pos_ = 0;
};

// The bounding-box diagonal of the nodes of a .poly file (its node section); kUnknown if
// it has none.
double poly_diagonal(const std::string& poly) {
  NumberLines lines(poly);
  std::vector<double> row;
  if (!lines.next(row) || row.empty()) return kUnknown;
  const long n = static_cast<long>(row[0]);
  if (n <= 0) return kUnknown;
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  for (long i = 0; i < n; ++i) {
    if (!lines.next(row) || row.size() < 4) return kUnknown;
    const Vec3 p(row[1], row[2], row[3]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

// Reads PREFIX.node and PREFIX.ele (TetGen format, 0- or 1-based as the .node's first
// index says) and measures every tet (kernels/constructions.hpp).
Shape measure_shape(const std::string& prefix, double diagonal) {
  Shape s;
  NumberLines node(prefix + ".node");
  std::vector<double> row;
  if (node.empty() || !node.next(row) || row.size() < 2 || row[1] != 3) {
    s.error = "cannot read " + prefix + ".node";
    return s;
  }
  const long n = static_cast<long>(row[0]);
  std::vector<Vec3> points;
  points.reserve(static_cast<std::size_t>(std::max(0L, n)));
  long base = 0;
  for (long i = 0; i < n; ++i) {
    if (!node.next(row) || row.size() < 4) {
      s.error = prefix + ".node: too few points";
      return s;
    }
    if (i == 0) base = static_cast<long>(row[0]);
    points.emplace_back(row[1], row[2], row[3]);
  }
  NumberLines ele(prefix + ".ele");
  if (ele.empty() || !ele.next(row) || row.size() < 2 || row[1] < 4) {
    s.error = "cannot read " + prefix + ".ele";
    return s;
  }
  const long m = static_cast<long>(row[0]);
  s.volume_threshold = std::isfinite(diagonal) ? kTinyVolumeFactor * diagonal * diagonal * diagonal : kUnknown;
  double min_angle = HUGE_VAL, max_angle = -HUGE_VAL, worst = 0;
  std::array<long, 3> below{0, 0, 0};
  long tiny = 0, infinite = 0;
  for (long t = 0; t < m; ++t) {
    if (!ele.next(row) || row.size() < 5) {
      s.error = prefix + ".ele: too few tets";
      return s;
    }
    std::array<const Vec3*, 4> v{};
    for (int k = 0; k < 4; ++k) {
      const long id = static_cast<long>(row[1 + k]) - base;
      if (id < 0 || id >= n) {
        s.error = prefix + ".ele: vertex id out of range";
        return s;
      }
      v[k] = &points[static_cast<std::size_t>(id)];
    }
    const auto angles = dihedral_angles(*v[0], *v[1], *v[2], *v[3]);
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (double a : angles) {
      const double deg = std::isfinite(a) ? a * 180.0 / M_PI : 0.0;  // NaN: a degenerate tet
      lo = std::min(lo, deg);
      hi = std::max(hi, deg);
    }
    min_angle = std::min(min_angle, lo);
    max_angle = std::max(max_angle, hi);
    for (std::size_t k = 0; k < kDihedralLimits.size(); ++k)
      if (lo < kDihedralLimits[k]) ++below[k];
    const double volume = (*v[1] - *v[0]).dot((*v[2] - *v[0]).cross(*v[3] - *v[0])) / 6.0;
    if (std::abs(volume) < s.volume_threshold) ++tiny;
    const double r = radius_edge_ratio(*v[0], *v[1], *v[2], *v[3]);
    if (std::isfinite(r)) worst = std::max(worst, r);
    else ++infinite;
  }
  s.computed = true;
  s.tets = static_cast<double>(m);
  s.min_dihedral_deg = m > 0 ? min_angle : kUnknown;
  s.max_dihedral_deg = m > 0 ? max_angle : kUnknown;
  for (std::size_t k = 0; k < below.size(); ++k) s.below[k] = static_cast<double>(below[k]);
  s.tiny_volume = std::isfinite(s.volume_threshold) ? static_cast<double>(tiny) : kUnknown;
  s.worst_ratio = m > 0 ? worst : kUnknown;
  s.infinite_ratio = static_cast<double>(infinite);
  return s;
}

// ---- one run of one engine ----

struct Stage {
  std::string name;
  double vertices = kUnknown, tets = kUnknown, seconds = kUnknown;
  bool completed = true;
};

struct Input {
  std::string label;   // "cube", "real/c22.mesh"
  std::string source;  // "generated" or "real"
  std::string path;    // the generated name, or the corpus file
  std::string stem;    // file-name stem in the work directory
};

struct SizeRow {
  std::string input, source, engine;
  double kappa = 0;
  std::string command;
  std::string terminated = "error";  // yes / timeout / error / refused (gen, convert)
  std::string error;
  std::string note;  // e.g. an empty mesh
  TimedRun run;
  double vertices = kUnknown, tets = kUnknown;
  std::string counts_source;
  std::vector<Stage> stages;
  std::string stages_source;
  double worst_ratio_not_near_collar = kUnknown;
  double input_diagonal = kUnknown;
  Shape shape;
  CheckOutcome check;
  double vertices_vs_tetgen = kUnknown, tets_vs_tetgen = kUnknown;
};

std::string joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) {
    if (!s.empty()) s += ' ';
    s += a;
  }
  return s;
}

// The words of a command-line fragment: split at blanks, '...' and "..." group.
std::vector<std::string> split_words(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (const char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
      else word += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(word);
  return words;
}

// The per-stage figures of a `sharpmesh mesh --stats` report, in stage order.
std::vector<Stage> stats_stages(const std::string& stats) {
  std::vector<Stage> stages;
  const auto list = json_after_key(stats, "stages");
  if (!list) return stages;
  const std::string_view text = *list;
  for (const char* sep : {"\"stage\":\"", "\"stage\": \""}) {
    for (auto pos = text.find(sep); pos != std::string_view::npos; pos = text.find(sep, pos + 1)) {
      const auto begin = pos + std::string_view(sep).size();
      const auto end = text.find('"', begin);
      if (end == std::string_view::npos) break;
      Stage s;
      s.name = std::string(text.substr(begin, end - begin));
      const auto block = json_stage_block(text, s.name);
      if (!block) continue;
      s.vertices = json_number(*block, "vertices").value_or(kUnknown);
      s.tets = json_number(*block, "tets").value_or(kUnknown);
      s.seconds = json_number(*block, "seconds").value_or(kUnknown);
      s.completed = json_bool_in(*block, "", "completed").value_or(true);
      stages.push_back(s);
    }
    if (!stages.empty()) break;
  }
  return stages;
}

// The stages a `sharpmesh mesh` run finished, from the lines its log prints as each
// ends (`[time] [sharpmesh] [info] stage 2b: 105781 vertices (+... inserted, ...), T tets,
// S s`): what is known of a run that was killed.
std::vector<Stage> log_stages(const std::string& log) {
  std::vector<Stage> stages;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find("] stage ");
    if (at == std::string::npos) continue;
    const auto colon = line.find(": ", at);
    if (colon == std::string::npos) continue;
    Stage s;
    s.name = line.substr(at + 8, colon - at - 8);
    const char* p = line.c_str() + colon + 2;
    char* q = nullptr;
    s.vertices = std::strtod(p, &q);
    if (q == p || std::string_view(q).rfind(" vertices", 0) != 0) continue;
    const auto tets = line.find("), ", colon);
    if (tets != std::string::npos) {
      p = line.c_str() + tets + 3;
      s.tets = std::strtod(p, &q);
      if (q != p && std::string_view(q).rfind(" tets, ", 0) == 0) s.seconds = std::strtod(q + 7, nullptr);
    }
    stages.push_back(s);
  }
  return stages;
}

// The child's own peak resident set: its VmHWM where it was measured, else ru_maxrss.
double peak_rss_mb(const TimedRun& r) { return std::isfinite(r.peak_hwm_mb) ? r.peak_hwm_mb : r.peak_mb; }

JsonObject row_json(const SizeRow& r) {
  JsonObject j;
  j.add("bench", "size").add("input", r.input).add("source", r.source).add("engine", r.engine).add("kappa", r.kappa);
  j.add("command", r.command);
  j.add("terminated", r.terminated).add("exit_code", r.run.exit_code);
  if (!r.error.empty()) j.add("error", r.error);
  j.add("wall_seconds", r.run.wall_seconds).add("cpu_seconds", r.run.cpu_seconds);
  j.add("peak_rss_mb", peak_rss_mb(r.run));
  if (r.run.started)
    j.add("peak_rss_source", std::isfinite(r.run.peak_hwm_mb) ? "VmHWM as it exited (or was killed)"
                                                               : "ru_maxrss (counts the bench's resident set at fork)");
  j.add("vertices", r.vertices).add("tets", r.tets);
  if (!r.counts_source.empty()) j.add("counts_source", r.counts_source);
  if (!r.note.empty()) j.add("note", r.note);
  if (r.engine == "sharpmesh") {
    std::string stages = "[";
    for (std::size_t i = 0; i < r.stages.size(); ++i) {
      JsonObject s;
      s.add("stage", r.stages[i].name).add("completed", r.stages[i].completed);
      s.add("vertices", r.stages[i].vertices).add("tets", r.stages[i].tets).add("seconds", r.stages[i].seconds);
      stages += (i ? "," : "") + s.str();
    }
    j.add_raw("stages", stages + "]");
    j.add("stages_source", r.stages_source);
    j.add("worst_ratio_not_near_collar", r.worst_ratio_not_near_collar);
  }
  j.add("input_diagonal", r.input_diagonal);
  // The shape, from the files (null when no mesh was written).
  j.add("min_dihedral_deg", r.shape.min_dihedral_deg).add("max_dihedral_deg", r.shape.max_dihedral_deg);
  j.add("tets_below_1deg", r.shape.below[0]).add("tets_below_5deg", r.shape.below[1]).add("tets_below_10deg", r.shape.below[2]);
  j.add("tiny_volume_threshold", r.shape.volume_threshold).add("tets_tiny_volume", r.shape.tiny_volume);
  j.add("worst_ratio", r.shape.worst_ratio).add("tets_infinite_ratio", r.shape.infinite_ratio);
  if (!r.shape.error.empty()) j.add("shape_error", r.shape.error);
  JsonObject c;
  c.add("terminated", r.check.terminated).add("exit_code", r.check.exit_code).add("wall_seconds", r.check.wall_seconds);
  add_check_verdicts(c, r.check);
  c.add("min_dihedral", r.check.min_dihedral).add("max_dihedral", r.check.max_dihedral).add("worst_ratio", r.check.worst_ratio);
  if (r.check.valid) j.add("check_passed", *r.check.valid);
  else j.add_null("check_passed");
  j.add("check", c);
  if (r.engine == "sharpmesh") j.add("vertices_vs_tetgen", r.vertices_vs_tetgen).add("tets_vs_tetgen", r.tets_vs_tetgen);
  return j;
}

// An integer with thousands separators ("105,781"), "-" when unknown.
std::string count_cell(double v) {
  if (!std::isfinite(v)) return "-";
  std::string digits = cell(std::abs(v), 0), out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return v < 0 ? "-" + out : out;
}

// A ratio: "2.5x", "1,419x", "-" when unknown.
std::string ratio_cell(double v) {
  if (!std::isfinite(v)) return "-";
  return (v < 100 ? cell(v, 1) : count_cell(v)) + "x";
}

// What a row of the table says for a run that left no result.
std::string outcome_cell(const SizeRow& r) {
  if (r.terminated == "timeout") return "timeout (" + cell(r.run.wall_seconds, 0) + " s)";
  return r.terminated + " (exit " + std::to_string(r.run.exit_code) + ")";
}

// "vertices / tets", or the outcome.
std::string size_cell(const SizeRow& r) {
  if (r.terminated != "yes" || !std::isfinite(r.vertices)) return outcome_cell(r);
  if (r.tets == 0) return "empty";
  return count_cell(r.vertices) + " / " + count_cell(r.tets);
}

std::string angle_cell(const SizeRow& r) {
  if (!std::isfinite(r.shape.min_dihedral_deg)) return "-";
  const double a = r.shape.min_dihedral_deg;
  if (a >= 0.01 || a == 0) return cell(a, 2) + "°";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1e°", a);  // numerically flat: 9.3e-15°
  return buf;
}

std::string slivers_cell(const SizeRow& r) {
  if (!r.shape.computed) return "-";
  return count_cell(r.shape.tiny_volume) + " / " + count_cell(r.shape.below[0]) + " / " + count_cell(r.shape.below[1]) +
         " / " + count_cell(r.shape.below[2]);
}

std::string check_cell(const SizeRow& r) {
  if (r.check.valid) return *r.check.valid ? "pass" : "FAIL";
  return r.check.terminated;
}

void print_table(const std::vector<SizeRow>& rows, bool with_tetgen, double kappa) {
  std::printf("\n| input | sharpmesh vertices / tets | min dihedral | tiny vol / <1° / <5° / <10° | check | s | CPU s | MB |");
  if (with_tetgen)
    std::printf(" TetGen vertices / tets | min dihedral | tiny vol / <1° / <5° / <10° | check | s | CPU s | MB | ratio of vertices |");
  std::printf("\n| --- | ---: | ---: | ---: | --- | ---: | ---: | ---: |");
  if (with_tetgen) std::printf(" ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: |");
  std::printf("\n");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SizeRow& r = rows[i];
    if (r.engine == "tetgen") continue;
    if (r.engine != "sharpmesh") {  // gen or convert refused the input
      std::printf("| %s | %s: %s |\n", r.input.c_str(), r.engine.c_str(), r.error.c_str());
      continue;
    }
    std::printf("| %s | %s | %s | %s | %s | %s | %s | %s |", r.input.c_str(), size_cell(r).c_str(), angle_cell(r).c_str(),
                slivers_cell(r).c_str(), check_cell(r).c_str(), cell(r.run.wall_seconds, 2).c_str(),
                cell(r.run.cpu_seconds, 2).c_str(), cell(peak_rss_mb(r.run), 0).c_str());
    if (with_tetgen) {
      const SizeRow* t = i + 1 < rows.size() && rows[i + 1].engine == "tetgen" ? &rows[i + 1] : nullptr;
      if (t) {
        std::printf(" %s | %s | %s | %s | %s | %s | %s | %s |", size_cell(*t).c_str(), angle_cell(*t).c_str(),
                    slivers_cell(*t).c_str(), check_cell(*t).c_str(), cell(t->run.wall_seconds, 2).c_str(),
                    cell(t->run.cpu_seconds, 2).c_str(), cell(peak_rss_mb(t->run), 0).c_str(),
                    ratio_cell(r.vertices_vs_tetgen).c_str());
      } else {
        std::printf(" - | - | - | - | - | - | - | - |");
      }
    }
    std::printf("\n");
  }
  std::printf("\n(tiny vol: tets of volume below 1e-9 L^3, L the input's bounding-box diagonal: flat tets and small ones; "
              "<N°: tets with a dihedral angle below N degrees; s: wall seconds; MB: peak resident memory; kappa %s)\n",
              short_number(kappa).c_str());

  // The paper's Table 1 beside our multiwheel run.
  const auto mw = std::find_if(rows.begin(), rows.end(),
                               [](const SizeRow& r) { return r.input == "multiwheel" && r.engine == "sharpmesh"; });
  std::printf("\nRand & Walkington (IMR 2008) Table 1, the multiwheel: vertices after each step\n\n");
  if (mw == rows.end()) {
    std::printf("(multiwheel not run)\n");
    std::fflush(stdout);
    return;
  }
  std::printf("| step | paper | sharpmesh (kappa %s, %s) |\n| --- | ---: | ---: |\n", short_number(kappa).c_str(),
              mw->terminated == "yes" ? "terminated" : outcome_cell(*mw).c_str());
  for (const PaperStep& p : kTable1) {
    std::string ours = "-";
    if (p.kappa == 0 || p.kappa == kappa) {
      for (const Stage& s : mw->stages)
        if (s.name == p.stage) ours = count_cell(s.vertices) + (s.completed ? "" : " (stopped)");
    } else {
      ours = "(other kappa)";
    }
    std::printf("| %s | %s | %s |\n", p.step, count_cell(p.vertices).c_str(), ours.c_str());
  }
  std::fflush(stdout);
}

// The names `sharpmesh gen` accepts, from its --help (`example TEXT:{a,b,...}`), without
// `wheel`: the parametric entry gen adds to gen::example_names() (with its defaults it is
// wheel20).
std::optional<std::vector<std::string>> gen_names(const std::string& tool, const std::string& work) {
  const std::string log = work + "/gen-help.log";
  const TimedRun r = run_timed({tool, "gen", "--help"}, log, kMinAuxTimeout);
  if (terminated_of(r) != "yes") return std::nullopt;
  const std::string help = slurp(log);
  const auto at = help.find("example TEXT:{");
  if (at == std::string::npos) return std::nullopt;
  const auto begin = at + std::string("example TEXT:{").size();
  const auto end = help.find('}', begin);
  if (end == std::string::npos) return std::nullopt;
  std::vector<std::string> names;
  std::stringstream list(help.substr(begin, end - begin));
  for (std::string n; std::getline(list, n, ',');)
    if (!n.empty() && n != "wheel") names.push_back(n);
  if (names.empty()) return std::nullopt;
  return names;
}

}  // namespace

int run_size_bench(const SizeBenchOptions& o, const char* argv0) {
  const auto found_tool = sharpmesh_executable(o.tool, argv0, "size");
  if (!found_tool) return 2;
  const std::string& tool = *found_tool;
  std::optional<std::string> tetgen;
  if (!o.no_tetgen) {
    tetgen = tetgen_executable(o.tetgen);
    if (!tetgen || ::access(tetgen->c_str(), X_OK) != 0) {
      std::fprintf(stderr, "sharpmesh-bench size: no TetGen executable %s (--tetgen PATH, or --no-tetgen)\n",
                   o.tetgen.c_str());
      return 2;
    }
  }
  if (!o.corpus.empty() && !fs::is_directory(fs::path(o.corpus) / "real")) {
    std::fprintf(stderr, "sharpmesh-bench size: no directory %s/real (--corpus)\n", o.corpus.c_str());
    return 2;
  }
  std::unique_ptr<TempDir> tmp;
  const std::string work = fs::absolute(work_directory(o.work, tmp)).string();

  // The inputs: the generated names, then the corpus files; --names keeps those listed.
  const auto names = gen_names(tool, work);
  if (!names) {
    std::fprintf(stderr, "sharpmesh-bench size: cannot read the example names from `%s gen --help`\n", tool.c_str());
    return 2;
  }
  std::vector<Input> inputs;
  for (const auto& n : *names) inputs.push_back({n, "generated", n, n});
  if (!o.corpus.empty()) {
    for (const auto& p : files_with_extensions(fs::path(o.corpus) / "real", kRealExtensions)) {
      std::string stem = "real_" + p.filename().string();
      std::replace(stem.begin(), stem.end(), '.', '_');
      inputs.push_back({"real/" + p.filename().string(), "real", p.string(), stem});
    }
  }
  if (!o.names.empty()) {
    std::vector<Input> chosen;
    for (const auto& n : o.names) {
      const auto it = std::find_if(inputs.begin(), inputs.end(), [&n](const Input& in) {
        return n == in.label || (in.source == "real" && n == fs::path(in.path).filename().string());
      });
      if (it == inputs.end()) {
        std::string known;
        for (const auto& in : inputs) known += (known.empty() ? "" : ", ") + in.label;
        std::fprintf(stderr, "sharpmesh-bench size: unknown input '%s' (--names; known: %s)\n", n.c_str(), known.c_str());
        return 2;
      }
      if (std::none_of(chosen.begin(), chosen.end(), [&it](const Input& c) { return c.label == it->label; }))
        chosen.push_back(*it);
    }
    inputs = chosen;
  }

  JsonLines json_lines(o.json);
  std::vector<SizeRow> rows;
  const auto emit = [&](const SizeRow& r) {
    json_lines.write(row_json(r));
    rows.push_back(r);
  };
  const double aux_timeout = std::max(o.timeout, kMinAuxTimeout);
  const std::string ks = short_number(o.kappa);
  const std::vector<std::string> extra = split_words(o.sharpmesh_args);

  for (const Input& in : inputs) {
    const std::string base = work + "/" + in.stem;
    const std::string poly = base + ".poly";
    // The PLC both programs mesh.
    const std::vector<std::string> prep =
        in.source == "generated" ? std::vector<std::string>{tool, "-q", "gen", in.path, "-o", poly}
                                 : std::vector<std::string>{tool, "-q", "convert", in.path, "-o", poly};
    const TimedRun made = run_timed(prep, base + ".prep.log", aux_timeout);
    if (terminated_of(made) != "yes") {
      SizeRow r;
      r.input = in.label;
      r.source = in.source;
      r.engine = in.source == "generated" ? "gen" : "convert";
      r.kappa = o.kappa;
      r.command = joined(prep);
      r.run = made;
      r.terminated = made.timed_out ? "timeout" : "refused";
      r.error = last_line(slurp(base + ".prep.log"));
      emit(r);
      continue;
    }
    const double diagonal = poly_diagonal(poly);

    // sharpmesh, default options.
    SizeRow sm;
    sm.input = in.label;
    sm.source = in.source;
    sm.engine = "sharpmesh";
    sm.kappa = o.kappa;
    sm.input_diagonal = diagonal;
    const std::string sm_prefix = base + ".sm";
    std::vector<std::string> sm_argv{tool, "mesh", poly, "-o", sm_prefix, "--kappa", ks, "--stats", sm_prefix + ".json"};
    sm_argv.insert(sm_argv.end(), extra.begin(), extra.end());
    sm.command = joined(sm_argv);
    fs::remove(sm_prefix + ".json");
    fs::remove(sm_prefix + ".node");
    fs::remove(sm_prefix + ".ele");
    sm.run = run_timed(sm_argv, sm_prefix + ".log", o.timeout, /*measure_peak=*/true);
    sm.terminated = terminated_of(sm.run);
    if (sm.terminated == "error") sm.error = last_line(slurp(sm_prefix + ".log"));
    if (sm.run.timed_out) {
      sm.stages = log_stages(slurp(sm_prefix + ".log"));
      sm.stages_source = "log: the stages finished before the timeout";
    } else {
      const std::string stats = slurp(sm_prefix + ".json");
      if (!stats.empty()) {
        sm.vertices = json_number_in(stats, "written", "vertices");
        sm.tets = json_number_in(stats, "written", "tets");
        sm.counts_source = "stats written.vertices, written.tets";
        sm.stages = stats_stages(stats);
        sm.stages_source = "stats";
        sm.worst_ratio_not_near_collar = json_number_in(stats, "theorem4", "worst_ratio_not_near_collar");
      }
      if (!std::isfinite(sm.vertices) && fs::exists(sm_prefix + ".node") && fs::exists(sm_prefix + ".ele")) {
        sm.vertices = header_count(sm_prefix + ".node");
        sm.tets = header_count(sm_prefix + ".ele");
        sm.counts_source = ".node/.ele headers";
      }
      if (fs::exists(sm_prefix + ".node") && fs::exists(sm_prefix + ".ele")) {
        sm.shape = measure_shape(sm_prefix, diagonal);
        sm.check = run_tool_check(tool, poly, sm_prefix, o.kappa, sm_prefix + ".check.log", aux_timeout);
      }
    }

    // TetGen on the same .poly: it writes BASE.1.node, .1.ele, ...
    SizeRow tg;
    tg.input = in.label;
    tg.source = in.source;
    tg.engine = "tetgen";
    tg.kappa = o.kappa;
    tg.input_diagonal = diagonal;
    if (tetgen) {
      const std::string tg_prefix = base + ".1";
      const std::vector<std::string> tg_argv{*tetgen, "-pq" + ks, poly};
      tg.command = joined(tg_argv);
      for (const char* ext : {".node", ".ele", ".face", ".edge"}) fs::remove(tg_prefix + ext);
      tg.run = run_timed(tg_argv, base + ".tg.log", o.timeout, /*measure_peak=*/true);
      tg.terminated = terminated_of(tg.run);
      if (tg.terminated == "error") tg.error = last_line(slurp(base + ".tg.log"));
      if (tg.terminated == "yes") {
        tg.vertices = header_count(tg_prefix + ".node");
        tg.tets = header_count(tg_prefix + ".ele");
        tg.counts_source = ".1.node/.1.ele headers";
        if (tg.vertices == 0 && !fs::exists(tg_prefix + ".ele")) {
          // TetGen removed every tet: its domain is empty (an open PLC encloses no volume).
          tg.tets = 0;
          tg.note = "empty mesh: TetGen's domain is empty (the PLC encloses no volume); no .1.ele written";
        } else {
          tg.shape = measure_shape(tg_prefix, diagonal);
          tg.check = run_tool_check(tool, poly, tg_prefix, o.kappa, base + ".tg.check.log", aux_timeout);
        }
      }
      if (sm.terminated == "yes" && tg.terminated == "yes") {
        sm.vertices_vs_tetgen = ratio(sm.vertices, tg.vertices);
        sm.tets_vs_tetgen = ratio(sm.tets, tg.tets);
      }
    }
    emit(sm);
    if (tetgen) emit(tg);
  }
  print_table(rows, tetgen.has_value(), o.kappa);
  return 0;
}

void add_size_command(CLI::App& app, const char* argv0, int& exit_code) {
  auto opts = std::make_shared<SizeBenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "size",
      "mesh size and shape: sharpmesh mesh (default options) vs tetgen -pq<kappa> on every generated input "
      "(and CORPUS/real/*), both measured from their files and checked: one JSON line per (input, engine), "
      "then a table and the paper's Table 1 beside the multiwheel run");
  cmd->add_option("--names", opts->names,
                  "only these inputs, comma-separated: names of `sharpmesh gen`, corpus files (c22.mesh or real/c22.mesh)")
      ->delimiter(',');
  cmd->add_option("--corpus", opts->corpus, "also mesh every input file of CORPUS/real/ (default: generated inputs only)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--kappa", opts->kappa, "radius-edge bound of both programs")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--timeout", opts->timeout, "seconds per meshing child process; killed after")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--tool", opts->tool, "the sharpmesh executable (default: beside sharpmesh-bench)");
  cmd->add_option("--tetgen", opts->tetgen, "the TetGen executable")->capture_default_str();
  cmd->add_flag("--no-tetgen", opts->no_tetgen, "run sharpmesh only");
  cmd->add_option("--sharpmesh-args", opts->sharpmesh_args, "more options for `sharpmesh mesh` (one string, split at blanks)");
  cmd->add_option("--json", opts->json, "also write the JSON lines to this file");
  cmd->add_option("--work", opts->work, "keep every output in this directory (default: a temporary one, removed)");
  cmd->callback([opts, argv0, &exit_code] { exit_code = run_size_bench(*opts, argv0); });
}

}  // namespace sharpmesh::bench
