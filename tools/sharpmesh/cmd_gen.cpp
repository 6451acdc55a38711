// `sharpmesh gen`: writes the example inputs of the paper's Section 5, and the controls and
// hard sharp cases the tests mesh, as .poly files (tools/gen/generators.hpp).
#include "sharpmesh/io/write_poly.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tools/gen/generators.hpp"
#include "tools/sharpmesh/commands.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace sharpmesh::cli {
namespace {

// More spokes (or fan triangles, comb plates, cone sides) than this make validation slow
// (all faces share the hub segment or apex) and the angles below 0.36 degrees.
constexpr int kMaxSpokes = 1000;

// The defaults of the parametric generators (tools/gen/generators.hpp), for an example
// given only some of its parameters.
constexpr int kFanCount = 10;
constexpr double kFanAngle = 3;
constexpr double kCombGap = 0.01;

struct GenOptions {
  std::string example;
  std::string output;
  int spokes = gen::WheelOptions{}.spokes;
  bool no_base = false;
  std::uint64_t seed = gen::kDefaultSeed;
  bool bases = false;
  std::optional<double> angle;
  std::optional<int> count;
};

// The names `gen` accepts: every gen::example_names() entry, plus `wheel` (its spokes and
// base chosen by --spokes and --no-base), listed before the fixed wheels.
std::vector<std::string> gen_names() {
  std::vector<std::string> names = gen::example_names();
  const auto wheels = std::find(names.begin(), names.end(), "wheel12");
  names.insert(wheels, "wheel");
  return names;
}

PlcInput generate(const GenOptions& o) {
  const std::string& e = o.example;
  if (e == "wheel") return gen::wheel({.spokes = o.spokes, .base = !o.no_base});
  if (e == "multiwheel" || e == "multiwheel_base") {
    return gen::multiwheel({.seed = o.seed, .bases = o.bases || e == "multiwheel_base"});
  }
  if (o.angle || o.count) {  // the named example with other parameters
    if (e == "needle") return gen::needle(*o.angle);
    if (e == "fan") return gen::fan(o.count.value_or(kFanCount), o.angle.value_or(kFanAngle));
    if (e == "comb") return gen::comb(*o.count, kCombGap);
    if (e == "cube_slit2deg") return gen::cube_slit(*o.angle);
    if (e == "cone") return gen::cone(*o.count);
  }
  return gen::example(e);
}

int run_gen(const GenOptions& o, const Context& context) {
  PlcInput input;
  try {
    input = generate(o);
  } catch (const std::invalid_argument& e) {  // a parameter out of the generator's range
    throw CLI::ValidationError(std::string(e.what()));
  }
  logger()->debug("gen {}: {} points, {} facets", o.example, input.points.size(),
                  input.facets.size());
  const Plc plc = Plc::build(input);  // validates: the generators' output is a valid PLC
  write_output(o.output, [&] { write_poly(plc, o.output); });
  print_result(context, "wrote " + o.output + ": " + o.example + ", " + describe(plc));
  return kExitSuccess;
}

}  // namespace

void add_gen_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<GenOptions>();
  CLI::App* sub = app.add_subcommand(
      "gen",
      "Write one of the paper's example inputs (Section 5), or a control or hard sharp case, "
      "as a TetGen .poly file");
  sub->add_option("example", options->example,
                  "pyramid: square pyramid, base 1x1, height 1; "
                  "cube: unit cube; "
                  "nested_cubes: cube [0,2]^3 holding cube [0.5,1.5]^3; "
                  "tjunction: unit cube + a face hanging from the top face; "
                  "needle: tetrahedron with a 1 deg (--angle) dihedral angle; "
                  "fan: 10 (--count) triangles 3 deg (--angle) apart sharing only a vertex; "
                  "comb: 8 (--count) plates 0.01 apart standing on a base face; "
                  "cube_slit2deg: unit cube + a face hinged on the bottom face at 2 deg "
                  "(--angle); "
                  "cone: cone of 64 (--count) apex triangles and a 64-gon base; "
                  "coplanar_squares_1e-2, coplanar_squares_1e-3: two unit squares in "
                  "parallel planes 0.01 or 0.001 apart; "
                  "lshape_hole: L-shaped face with a square hole; "
                  "wheel: rectangular spokes on a hub segment beside a disjoint base face "
                  "(--spokes, --no-base); "
                  "wheel12, wheel20, wheel20_nobase: the wheel with 12 or 20 spokes, with or "
                  "without base; "
                  "multiwheel: the 100 wheels of the paper's Table 1 (--seed, --bases); "
                  "multiwheel_base: the same with a base face per wheel (--seed)")
      ->required()
      ->check(CLI::IsMember(gen_names()));
  sub->add_option("-o,--output", options->output, "Output .poly file")->required();
  auto* spokes = sub->add_option("--spokes", options->spokes,
                                 "wheel: number of spokes, 360/K degrees apart (default 20)")
                     ->check(CLI::Range(1, kMaxSpokes));
  auto* no_base = sub->add_flag("--no-base", options->no_base, "wheel: omit the base face");
  auto* seed = sub->add_option("--seed", options->seed,
                               "multiwheel, multiwheel_base: random seed (default 2008)");
  auto* bases =
      sub->add_flag("--bases", options->bases, "multiwheel: give every wheel a base face too");
  auto* angle = sub->add_option("--angle", options->angle,
                                "needle: dihedral angle at the sharp edge (default 1); fan: "
                                "angle between adjacent triangles (default 3); cube_slit2deg: "
                                "angle of the slit to the bottom face (default 2); in degrees");
  auto* count = sub->add_option("--count", options->count,
                                "fan: number of triangles (default 10); comb: number of "
                                "plates (default 8); cone: number of sides (default 64)")
                    ->check(CLI::Range(1, kMaxSpokes));

  sub->callback([options, &context, spokes, no_base, seed, bases, angle, count] {
    // Options of some examples only are refused for the others (rather than ignored).
    const std::map<std::string, std::set<std::string>> owners{
        {"--spokes", {"wheel"}},
        {"--no-base", {"wheel"}},
        {"--seed", {"multiwheel", "multiwheel_base"}},
        {"--bases", {"multiwheel"}},
        {"--angle", {"needle", "fan", "cube_slit2deg"}},
        {"--count", {"fan", "comb", "cone"}}};
    for (const CLI::Option* opt : {spokes, no_base, seed, bases, angle, count}) {
      const std::string name = opt->get_name();
      const std::set<std::string>& owner = owners.at(name);
      if (opt->count() > 0 && !owner.contains(options->example)) {
        std::string list;
        for (const std::string& e : owner) list += (list.empty() ? "'" : ", '") + e + "'";
        throw CLI::ValidationError(name,
                                   "applies to " + list + " only, not '" + options->example + "'");
      }
    }
    context.run = [options, &context] { return run_gen(*options, context); };
  });
}

}  // namespace sharpmesh::cli
