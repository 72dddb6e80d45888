// Every input the fuzz targets (tests/fuzz/, scripts/fuzz.sh) found failing before a fix, fed to
// the same reader in the normal build: each must now be refused with an InputError whose message
// holds the text of its NAME.expect file (the key, dataset or attribute named).
#include <gtest/gtest.h>
#include <mpi.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "fuzz_harness.hpp"

#ifndef WETCD_SOURCE_DIR
#error "WETCD_SOURCE_DIR must be defined by the build"
#endif

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// (input, expected text) of the saved inputs of one target.
std::vector<std::pair<fs::path, std::string>> saved(const std::string& target) {
  std::vector<std::pair<fs::path, std::string>> cases;
  const fs::path dir = fs::path(WETCD_SOURCE_DIR) / "tests/fuzz/regressions" / target;
  if (!fs::is_directory(dir)) return cases;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".expect") continue;
    fs::path expect = entry.path();
    expect += ".expect";
    std::string text = slurp(expect);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    cases.emplace_back(entry.path(), text);
  }
  std::sort(cases.begin(), cases.end());
  return cases;
}

fs::path scratch_dir() {
  const fs::path d = fs::temp_directory_path() / ("wetcd-fuzz-regressions-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

template <class Feed>
void expect_refusals(const std::string& target, std::size_t at_least, Feed feed) {
  const auto cases = saved(target);
  EXPECT_GE(cases.size(), at_least) << "saved inputs of " << target << " are missing";
  for (const auto& [input, expected] : cases) {
    SCOPED_TRACE(input.string());
    ASSERT_FALSE(expected.empty()) << "no .expect file beside the input";
    const std::string bytes = slurp(input);
    const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
    const wetcd::fuzz::Refusal r = feed(data, bytes.size());
    ASSERT_TRUE(r.has_value()) << "accepted, expected an InputError naming " << expected;
    EXPECT_NE(r->find(expected), std::string::npos) << "message: " << *r;
  }
}

}  // namespace

// Before the fixes: yaml-cpp's BadConversion escaped for a key that is not a plain name
// ([a]: 1, at the top, in a section, a wall or a phase's set), and end / dt beyond 2^63 steps was
// converted to an integer (undefined behaviour).
TEST(FuzzRegressions, SceneInputsAreRefusedByKey) {
  expect_refusals("scene", 5, [](const std::uint8_t* d, std::size_t n) { return wetcd::fuzz::feed_scene(d, n); });
}

TEST(FuzzRegressions, SetInputsAreRefusedByKey) {
  expect_refusals("set", 2, [](const std::uint8_t* d, std::size_t n) { return wetcd::fuzz::feed_set(d, n); });
}

// Before the fix: a dataset that claims 2^36 rows (its storage never written, so the file is
// 16 to 25 kB) made read_state_file allocate that many values (512 GiB for /particles/id, the
// row vector of /walls/name: std::bad_alloc, or the kernel's OOM killer).
TEST(FuzzRegressions, CheckpointInputsAreRefusedByDataset) {
  const wetcd::parallel::Communicator comm(MPI_COMM_WORLD);
  const std::string scratch = scratch_dir().string();
  expect_refusals("checkpoint", 2, [&](const std::uint8_t* d, std::size_t n) {
    return wetcd::fuzz::feed_checkpoint(d, n, scratch, comm);
  });
  fs::remove_all(scratch);
}

// The harness itself: a checkpoint seed of the corpus is read, and the same file cut in half is
// refused with a message naming it, so the fuzz target reaches read_state_file past the checks.
TEST(FuzzHarness, CheckpointSeedIsReadAndItsTruncationRefused) {
  const wetcd::parallel::Communicator comm(MPI_COMM_WORLD);
  const std::string scratch = scratch_dir().string();
  const std::string seed = slurp(fs::path(WETCD_SOURCE_DIR) / "tests/fuzz/corpus/checkpoint/raw_dry");
  ASSERT_GT(seed.size(), 1000u);
  const auto* data = reinterpret_cast<const std::uint8_t*>(seed.data());
  EXPECT_FALSE(wetcd::fuzz::feed_checkpoint(data, seed.size(), scratch, comm).has_value());
  const wetcd::fuzz::Refusal cut = wetcd::fuzz::feed_checkpoint(data, seed.size() / 2, scratch, comm);
  ASSERT_TRUE(cut.has_value());
  EXPECT_NE(cut->find(scratch + "/checkpoint.h5"), std::string::npos) << *cut;
  fs::remove_all(scratch);
}

// The structured mode: a plan whose first choice leaves the root attribute `complete` out is
// refused as an unfinished file.
TEST(FuzzHarness, CheckpointPlanWithoutCompleteIsRefused) {
  const wetcd::parallel::Communicator comm(MPI_COMM_WORLD);
  const std::string scratch = scratch_dir().string();
  const std::uint8_t plan[] = {1, 7};  // structured; attribute `complete`: choice 7 = left out
  const wetcd::fuzz::Refusal r = wetcd::fuzz::feed_checkpoint(plan, sizeof plan, scratch, comm);
  ASSERT_TRUE(r.has_value());
  EXPECT_NE(r->find("is incomplete (root attribute complete = 1 is missing"), std::string::npos) << *r;
  fs::remove_all(scratch);
}
