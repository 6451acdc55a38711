// The main of every test executable: doctest's, after one check. A run restricted to
// suites "needs:<resource>" (the way tests/CMakeLists.txt registers the cases that need
// the third-party corpus, gmsh, meshio, VTK or TetGen) exits with 77, which ctest reports
// as skipped, when a resource is missing (tests/test_inputs.hpp).
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include "tests/test_inputs.hpp"

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace {

constexpr int kSkipped = 77;
constexpr std::string_view kNeeds = "needs:";

// The resources named by --test-suite=needs:a,needs:b (or -ts=...).
std::vector<std::string> needed_resources(int argc, char** argv) {
  std::vector<std::string> out;
  for (int i = 1; i < argc; ++i) {
    std::string_view arg = argv[i];
    for (std::string_view flag : {"--test-suite=", "-ts="}) {
      if (!arg.starts_with(flag)) continue;
      std::string_view list = arg.substr(flag.size());
      while (!list.empty()) {
        const auto comma = list.find(',');
        const std::string_view item = list.substr(0, comma);
        if (item.starts_with(kNeeds)) out.emplace_back(item.substr(kNeeds.size()));
        list = comma == std::string_view::npos ? std::string_view{} : list.substr(comma + 1);
      }
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  for (const std::string& r : needed_resources(argc, argv)) {
    const auto a = sharpmesh::test::resource(r);
    if (!a.present) {
      std::printf("SKIPPED: the test cases of suite needs:%s: %s\n", r.c_str(), a.why_not.c_str());
      return kSkipped;
    }
  }
  doctest::Context context(argc, argv);
  return context.run();
}
