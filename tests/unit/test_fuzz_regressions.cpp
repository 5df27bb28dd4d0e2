// Replays what the fuzzers found (tests/fuzz/regressions/TARGET/, each input a crash or a
// sanitizer report once) and their seed corpus through the same functions the libFuzzer harnesses
// call (tests/fuzz/targets.hpp): every input is read or refused with a femdem::Error, nothing else
// escapes. Under FEMDEM_SANITIZE (.ci/run's second build) a memory error here fails the test.
#include "fuzz/targets.hpp"
#include "support.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <map>

using namespace femdem;
namespace fs = std::filesystem;

namespace {
/// The inputs under tests/fuzz/DIR/TARGET/, by target.
std::map<std::string, std::vector<fs::path>> inputs(const std::string& dir) {
  std::map<std::string, std::vector<fs::path>> found;
  for (const char* target : {"scene", "gmsh", "particles"}) {
    const fs::path d = test::source_dir / "tests" / "fuzz" / dir / target;
    auto& list = found[target];
    if (fs::is_directory(d))
      for (const auto& e : fs::directory_iterator(d))
        if (e.is_regular_file() && e.path().filename() != ".gitkeep") list.push_back(e.path());
    std::sort(list.begin(), list.end());
  }
  return found;
}

void replay(const std::string& target, const std::string& bytes) {
  if (target == "scene") fuzz::scene(bytes);
  else if (target == "gmsh") fuzz::gmsh(bytes);
  else fuzz::particles(bytes);
}
}  // namespace

TEST_CASE("fuzz regressions: every input the fuzzers found is read or refused with a femdem::Error",
          "[unit][fuzz]") {
  std::size_t n = 0;
  for (const auto& [target, files] : inputs("regressions"))
    for (const auto& f : files) {
      INFO(f.string());
      CHECK_NOTHROW(replay(target, test::read_text(f)));
      ++n;
    }
  // the folder holds at least the Gmsh finding: an empty replay (a moved folder) fails
  CHECK(n >= 1);
}

TEST_CASE("fuzz corpus: the seeds are valid inputs, and their truncations are refused cleanly", "[unit][fuzz]") {
  const auto corpus = inputs("corpus");
  // the seeds are the examples' scenes and meshes in both Gmsh formats: valid input
  REQUIRE(corpus.at("scene").size() >= 8);
  REQUIRE(corpus.at("gmsh").size() == 6);
  REQUIRE(corpus.at("particles").size() == 4);
  for (const auto& f : corpus.at("gmsh")) {
    INFO(f.string());
    const std::string text = test::read_text(f);
    const bool three = f.filename().string().starts_with("box");
    const Index elements = three ? io::parse_gmsh<3>(text, f.string()).n_elements() : io::parse_gmsh<2>(text, f.string()).n_elements();
    CHECK(elements >= 4);
  }
  for (const auto& f : corpus.at("particles")) {
    INFO(f.string());
    const std::string text = test::read_text(f);
    const bool three = f.filename().string().find("3d") != std::string::npos;
    const std::size_t n = three ? io::parse_particles_csv<3>(text, f.string()).size() : io::parse_particles_csv<2>(text, f.string()).size();
    CHECK(n >= 1);
  }
  for (const auto& f : corpus.at("scene")) {
    if (!f.filename().string().starts_with("docs_")) {  // (the docs' snippets are parts of scenes)
      INFO(f.string());
      CHECK_NOTHROW(io::parse_scene(test::read_text(f), f));
    }
  }
  // every prefix of every seed (what a truncated download or a full disk leaves) reads or is refused
  std::size_t n = 0;
  for (const auto& [target, files] : corpus)
    for (const auto& f : files) {
      const std::string text = test::read_text(f);
      for (std::size_t cut = 0; cut < text.size(); cut += std::max<std::size_t>(1, text.size() / 97)) {
        INFO(f.string() << " cut at " << cut);
        CHECK_NOTHROW(replay(target, text.substr(0, cut)));
        ++n;
      }
    }
  CHECK(n > 1000);
}

TEST_CASE("fuzz finding: a Gmsh count beyond the file's bytes is refused before anything is allocated", "[unit][fuzz]") {
  // libFuzzer (tools/fuzz.sh) found a node block declaring 2 500 000 004 164 nodes: the reader
  // allocated their tags (20 TB) before reading one
  const std::string text =
      test::read_text(test::source_dir / "tests/fuzz/regressions/gmsh/node_block_count_beyond_file.msh");
  CHECK_THROWS_WITH(io::parse_gmsh<2>(text, "cut.msh"),
                    Catch::Contains("cut.msh") && Catch::Contains("the number of nodes in a block is 2500000004164") &&
                        Catch::Contains("bytes left"));
}
