// The sharpmesh command line tool: one subcommand per .cpp file (cmd_<name>.cpp), each
// registered on the application by its add_<name>_command function.
//
// A subcommand parses into its own options struct; its CLI11 callback (run once parsing
// succeeded) stores the work to do in Context::run, which main() calls after setting up
// logging. So parsing and usage errors (exit 2) happen before any work, and all errors of
// the work itself are mapped to exit codes in one place (main.cpp; docs/tool.md, "Exit
// codes"): 0 success, 1 the vertex limit, an invalid result or an internal error, 2 bad
// input (PrecisionError included), bad usage, an output that is an input file or an
// output file that cannot be written.
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <CLI/CLI.hpp>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace sharpmesh::cli {

// Exit codes of the tool.
inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;   // vertex limit (partial mesh written), invalid result, internal error
inline constexpr int kExitBadInput = 2;  // bad input file or bad usage

// State shared by main() and the subcommands.
struct Context {
  // Set by the chosen subcommand's callback; returns the exit code.
  std::function<int()> run;
  // --quiet: the tool prints no results to stdout (errors still go to stderr).
  bool quiet = false;
};

// `sharpmesh gen pyramid|wheel|multiwheel ... -o FILE.poly`
void add_gen_command(CLI::App& app, Context& context);
// `sharpmesh convert INPUT -o OUT.poly`
void add_convert_command(CLI::App& app, Context& context);
// `sharpmesh check INPUT PREFIX [--kappa K] [--json]`
void add_check_command(CLI::App& app, Context& context);
// sharpmesh mesh INPUT [-o PREFIX] [--until STAGE] ...: run the pipeline (cmd_mesh.cpp).
void add_mesh_command(CLI::App& app, Context& context);

// An output file could not be written (a bad -o path, a full disk): like bad usage, the
// tool exits 2. The message names the file and the system's reason.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `write` (which writes `path`), turning its I/O failures (std::system_error, as
// the io/ writers throw) into OutputError.
template <class Write>
void write_output(const std::string& path, Write&& write) {
  try {
    std::forward<Write>(write)();
  } catch (const std::system_error& e) {
    const std::string what = e.what();
    throw OutputError(what.find(path) == std::string::npos ? path + ": " + what : what);
  }
}

// Validators for numeric options, run on the option's text before CLI11 converts it, so
// that `-5` is not wrapped into a huge unsigned number, `nan` and `inf` never reach the
// library, and the message says plainly what is allowed ("--box-margin: expected a
// positive number at most 1e+06, found '0'"; CLI11 prints the option's name first).
//
// A finite number in [lo, hi] (lo excluded when lo_open); `what` describes the range.
CLI::Validator finite_number(double lo, double hi, bool lo_open, const std::string& what);
// A whole number in [0, hi] written in decimal digits only.
CLI::Validator whole_number(std::uint64_t hi, const std::string& what);

// One line describing a validated PLC's input features (box excluded) and its smallest
// angles, e.g. "5 vertices, 8 segments, 5 faces; smallest angles: ...".
std::string describe(const Plc& plc);

// Prints a result line to stdout unless --quiet.
void print_result(const Context& context, const std::string& line);

}  // namespace sharpmesh::cli
