// `sharpmesh convert`: reads any supported input, validates it as a PLC and writes the
// .poly file that `sharpmesh mesh` would mesh.
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/write_poly.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tools/sharpmesh/commands.hpp"
#include "tools/sharpmesh/outputs.hpp"

#include <memory>
#include <string>
#include <vector>

namespace sharpmesh::cli {
namespace {

struct ConvertOptions {
  std::string input;
  std::string output;
  bool no_merge_coplanar = false;
};

int run_convert(const ConvertOptions& o, const Context& context) {
  ReadOptions read;
  read.merge_coplanar = !o.no_merge_coplanar;
  const PlcInput input = read_input(o.input, read);
  logger()->debug("read {}: {} points, {} facets, {} segments", o.input, input.points.size(),
                  input.facets.size(), input.segments.size());
  // Validate before writing anything: a bad input never touches the output file, and the
  // write itself replaces the output atomically.
  const Plc plc = Plc::build(input);
  const std::vector<std::string> inputs =
      input.files.empty() ? std::vector<std::string>{o.input} : input.files;
  if (const auto [out, in] = overwritten_input({o.output}, inputs); !out.empty())
    throw OutputError(out + " would write over the input file " + in +
                      "; choose another -o FILE (nothing written)");
  write_output(o.output, [&] { write_poly(plc, o.output); });
  print_result(context, "wrote " + o.output + ": " + describe(plc));
  return kExitSuccess;
}

}  // namespace

void add_convert_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Validate an input (.poly, .smesh, .off, .stl, ...) and write it as a .poly file");
  sub->add_option("input", options->input, "Input file")->required();
  sub->add_option("-o,--output", options->output, "Output .poly file")->required();
  sub->add_flag("--no-merge-coplanar", options->no_merge_coplanar,
                "Surface meshes (.off, .stl, ...): keep every triangle as its own face "
                "instead of merging adjacent coplanar triangles into one face");
  sub->callback([options, &context] {
    context.run = [options, &context] { return run_convert(*options, context); };
  });
}

}  // namespace sharpmesh::cli
