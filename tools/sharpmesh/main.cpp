// sharpmesh: the command line tool (docs/tool.md is its reference).
#include "sharpmesh/io/atomic_file.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "tools/sharpmesh/commands.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <thread>

#include <pthread.h>
#include <signal.h>

#ifndef SHARPMESH_VERSION
#define SHARPMESH_VERSION "0.1.0"  // the project version; CMake may pass the real one
#endif

namespace {

// SIGINT, SIGTERM, SIGHUP: remove the temporary files being written (a half-written
// output is never renamed into place, io/atomic_file.hpp), then die of the signal as
// before, so the caller still sees it. The signals are blocked in the main thread before
// any other thread exists, so every thread (oneTBB's workers too) inherits the mask, and
// one thread of the tool's own takes them with sigwait: a handler would run in whichever
// thread the kernel picks, where the writer's own blocking does not reach, and could
// remove the temporaries while one is half registered or a set of renames is half done.
// quiesce_and_remove_temporary_files waits for those steps to finish.
void install_signal_thread() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, sig);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    if (sigwait(&set, &sig) != 0) return;
    sharpmesh::quiesce_and_remove_temporary_files();
    std::signal(sig, SIG_DFL);
    sigset_t one;
    sigemptyset(&one);
    sigaddset(&one, sig);
    pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
    std::raise(sig);
  }).detach();
}

void print_error(const std::string& message) {
  std::cerr << "sharpmesh: error: " << message << '\n';
}

// Log level for the library's logger: -q shows errors only, default info, -v debug,
// -vv (and more) trace.
spdlog::level::level_enum log_level(bool quiet, int verbose) {
  if (quiet) return spdlog::level::err;
  if (verbose >= 2) return spdlog::level::trace;
  if (verbose == 1) return spdlog::level::debug;
  return spdlog::level::info;
}

int run(int argc, char** argv) {
  using namespace sharpmesh;
  using namespace sharpmesh::cli;

  CLI::App app{"sharpmesh " SHARPMESH_VERSION
               " - quality conforming Delaunay tetrahedralization of PLCs with small angles "
               "(Rand & Walkington, IMR 2008)",
               "sharpmesh"};
  app.set_version_flag("--version", "sharpmesh " SHARPMESH_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // global options may also follow the subcommand

  Context context;
  int verbose = 0;
  auto* quiet =
      app.add_flag("-q,--quiet", context.quiet, "Print no results to stdout and log errors only");
  app.add_flag("-v,--verbose", verbose, "Log more details (repeat for more: -vv)")->excludes(quiet);

  add_gen_command(app, context);
  add_convert_command(app, context);
  add_check_command(app, context);
  add_mesh_command(app, context);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      return app.exit(e);  // --help, --version: printed to stdout, exit 0
    }
    print_error(std::string(e.what()) + "\nRun 'sharpmesh --help' for usage.");
    return kExitBadInput;
  }

  logger()->set_level(log_level(context.quiet, verbose));
  if (!context.run) {
    print_error("no command given; run 'sharpmesh --help' for usage");
    return kExitBadInput;
  }
  try {
    return context.run();
  } catch (const InputError& e) {
    print_error(e.what());
    return kExitBadInput;
  } catch (const OutputError& e) {
    print_error(e.what());
    return kExitBadInput;
  } catch (const CLI::ParseError& e) {  // a usage error found while running
    print_error(e.what());
    return kExitBadInput;
  } catch (const PrecisionError& e) {  // features closer than doubles resolve: bad input
    print_error(e.what());
    return kExitBadInput;
  } catch (const MeshingError& e) {
    print_error(e.what());
    return kExitFailure;
  } catch (const std::exception& e) {
    print_error(std::string("internal error: ") + e.what());
    return kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  install_signal_thread();
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // e.g. allocation failure while setting up
    print_error(std::string("internal error: ") + e.what());
  } catch (...) {
    print_error("internal error: unknown exception");
  }
  return sharpmesh::cli::kExitFailure;
}
