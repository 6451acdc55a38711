// `sharpmesh gen`: writes the example inputs of the paper's Section 5 as .poly files.
#include "sharpmesh/io/write_poly.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tools/gen/generators.hpp"
#include "tools/sharpmesh/commands.hpp"

#include <map>
#include <memory>
#include <string>

namespace sharpmesh::cli {
namespace {

// More spokes than this make validation slow (all faces share the hub segment) and the
// angles below 0.36 degrees.
constexpr int kMaxSpokes = 1000;

struct GenOptions {
  std::string example;
  std::string output;
  int spokes = gen::WheelOptions{}.spokes;
  bool no_base = false;
  std::uint64_t seed = gen::kDefaultSeed;
  bool bases = false;
};

PlcInput generate(const GenOptions& o) {
  if (o.example == "pyramid") return gen::pyramid();
  if (o.example == "wheel") return gen::wheel({.spokes = o.spokes, .base = !o.no_base});
  return gen::multiwheel({.seed = o.seed, .bases = o.bases});
}

int run_gen(const GenOptions& o, const Context& context) {
  const PlcInput input = generate(o);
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
      "gen", "Write one of the paper's example inputs (Section 5) as a TetGen .poly file");
  sub->add_option("example", options->example,
                  "pyramid: square pyramid, base 1x1, height 1; "
                  "wheel: rectangular spokes on a hub segment beside a disjoint base face; "
                  "multiwheel: the 100 wheels of the paper's Table 1")
      ->required()
      ->check(CLI::IsMember({"pyramid", "wheel", "multiwheel"}));
  sub->add_option("-o,--output", options->output, "Output .poly file")->required();
  auto* spokes = sub->add_option("--spokes", options->spokes,
                                 "wheel: number of spokes, 360/K degrees apart (default 20)")
                     ->check(CLI::Range(1, kMaxSpokes));
  auto* no_base = sub->add_flag("--no-base", options->no_base, "wheel: omit the base face");
  auto* seed = sub->add_option("--seed", options->seed, "multiwheel: random seed (default 2008)");
  auto* bases =
      sub->add_flag("--bases", options->bases, "multiwheel: give every wheel a base face too");

  sub->callback([options, &context, spokes, no_base, seed, bases] {
    // Options of one example only are refused for the others (rather than ignored).
    const std::map<std::string, std::string> owner{{"--spokes", "wheel"},
                                                   {"--no-base", "wheel"},
                                                   {"--seed", "multiwheel"},
                                                   {"--bases", "multiwheel"}};
    for (const CLI::Option* opt : {spokes, no_base, seed, bases}) {
      const std::string name = opt->get_name();
      if (opt->count() > 0 && owner.at(name) != options->example) {
        throw CLI::ValidationError(
            name, "applies to '" + owner.at(name) + "' only, not '" + options->example + "'");
      }
    }
    context.run = [options, &context] { return run_gen(*options, context); };
  });
}

}  // namespace sharpmesh::cli
