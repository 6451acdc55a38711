// `sharpmesh check INPUT PREFIX`: validates a mesh from its files alone against its input
// (io/mesh_check.hpp; docs/check.md). Exit 0 when the mesh triangulates the convex hull
// or a domain bounded by input faces (--hull, --domain; by default whichever the boundary
// calls for), is Delaunay and conforms to the input; 1 when not; 2 when a file cannot be
// read.
#include "sharpmesh/io/mesh_check.hpp"
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/read_tetgen_mesh.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tools/sharpmesh/commands.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <string>

namespace sharpmesh::cli {
namespace {

struct CheckCommandOptions {
  std::string input;
  std::string prefix;
  double kappa = 2;
  double tolerance = CheckOptions{}.relative_tolerance;
  bool json = false;
  bool no_merge_coplanar = false;
  bool hull = false, domain = false;  // the statement of (a); neither: automatic
  bool empty_spheres = false;
};

// PREFIX may also be given as one of its files (PREFIX.node, PREFIX.ele, ...).
std::string strip_mesh_extension(const std::string& prefix) {
  for (const char* ext : {".node", ".ele", ".face", ".edge"}) {
    const std::string e = ext;
    if (prefix.size() > e.size() && prefix.compare(prefix.size() - e.size(), e.size(), e) == 0)
      return prefix.substr(0, prefix.size() - e.size());
  }
  return prefix;
}

int run_check(const CheckCommandOptions& o, const Context& context) {
  ReadOptions read;
  read.merge_coplanar = !o.no_merge_coplanar;
  // The input as given: the enclosing box is the mesher's (its margin is an option), so
  // the box features are not checked; the mesh's hull is checked in (a) instead.
  Plc::Options plc_options;
  plc_options.add_box = false;
  const Plc plc = Plc::build(read_input(o.input, read), plc_options);
  const std::string prefix = strip_mesh_extension(o.prefix);
  const TetgenMesh files = read_tetgen_mesh(prefix);
  logger()->debug("read {}: {} vertices, {} tets, {} faces, {} edges", prefix,
                  files.mesh.points.size(), files.mesh.tets.size(), files.mesh.faces.size(),
                  files.mesh.edges.size());

  CheckOptions options;
  options.kappa = o.kappa;
  options.relative_tolerance = o.tolerance;
  options.id_base = files.index_base;
  options.covers = o.hull ? CoverMode::hull : o.domain ? CoverMode::domain : CoverMode::automatic;
  options.empty_spheres_in_hull = o.empty_spheres;
  const CheckReport report = check_mesh(plc, files.mesh, options);
  if (o.json) {
    print_result(context, to_json(report));
  } else {
    std::string text = summary(report);
    if (!text.empty() && text.back() == '\n') text.pop_back();
    print_result(context, "checked " + prefix + " against " + o.input + "\n" + text);
  }
  return report.valid() ? kExitSuccess : kExitFailure;
}

}  // namespace

void add_check_command(CLI::App& app, Context& context) {
  auto options = std::make_shared<CheckCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "check",
      "Validate a mesh (PREFIX.node/.ele, TetGen format) against its input: a triangulation of "
      "the convex hull or of a domain bounded by the input's faces, Delaunay, conforming to every "
      "input vertex, segment and face; quality histograms. Exit 0 valid, 1 invalid, 2 unreadable");
  sub->add_option("input", options->input, "The input the mesh was made from (.poly, .off, ...)")
      ->required();
  sub->add_option("prefix", options->prefix,
                  "The mesh: PREFIX.node and PREFIX.ele (PREFIX.face and PREFIX.edge when present)")
      ->required();
  sub->add_option("--kappa", options->kappa,
                  "Radius-edge ratio threshold of the quality count (not a failure criterion)")
      ->check(finite_number(0, HUGE_VAL, true, "a positive number"))
      ->capture_default_str();
  sub->add_option("--tolerance", options->tolerance,
                  "How far a Steiner point may be off its segment or face, relative to the size "
                  "of the input (max of its bounding box diagonal and largest coordinate)")
      ->check(finite_number(0, HUGE_VAL, false, "a non-negative number"))
      ->capture_default_str();
  auto* hull = sub->add_flag("--hull", options->hull,
                             "Prove that the tets triangulate the convex hull of their vertices "
                             "(default: when the boundary is one convex surface)");
  sub->add_flag("--domain", options->domain,
                "Prove that the tets triangulate a domain bounded by the input's faces, without "
                "its holes (default: when the boundary is not one convex surface)")
      ->excludes(hull);
  sub->add_flag("--empty-spheres", options->empty_spheres,
                "Test every tet's circumsphere against every vertex for the hull too (always done "
                "for a domain)");
  sub->add_flag("--json", options->json, "Print the report as one line of JSON");
  sub->add_flag("--no-merge-coplanar", options->no_merge_coplanar,
                "Surface meshes (.off, .stl, ...): keep every triangle as its own face");
  sub->callback([options, &context] {
    context.run = [options, &context] { return run_check(*options, context); };
  });
}

}  // namespace sharpmesh::cli
