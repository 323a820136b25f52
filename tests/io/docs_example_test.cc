// docs/scene-format.md's examples and the shipped examples/ must really load.
#include <filesystem>
#include <string>
#include <vector>

#include "common/formats/spec_file.h"
#include "gtest/gtest.h"
#include "tests/io/test_files.h"

namespace bpmcal {
namespace {

const std::string kRoot = BPMCAL_SOURCE_DIR;

// The bodies of the ```json fenced blocks of a Markdown text, in order.
std::vector<std::string> JsonBlocks(const std::string& md) {
  std::vector<std::string> blocks;
  size_t at = 0;
  while ((at = md.find("```json\n", at)) != std::string::npos) {
    at += 8;
    const size_t end = md.find("```", at);
    if (end == std::string::npos) break;
    blocks.push_back(md.substr(at, end - at));
    at = end + 3;
  }
  return blocks;
}

TEST(SceneFormatDoc, EveryJsonBlockParsesAndTheCompleteExampleIsTheShippedFile) {
  const std::string md = testing_io::ReadAll(kRoot + "/docs/scene-format.md");
  const std::vector<std::string> blocks = JsonBlocks(md);
  ASSERT_GE(blocks.size(), 3u) << "docs/scene-format.md lost its examples";
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    // Fragments are SimulationSpec JSON too (e.g. {"scene": {"walls": [...]}}).
    v1::SimulationSpec fragment;
    const absl::Status st = ParseJson(blocks[k], "", &fragment);
    EXPECT_TRUE(st.ok()) << "block " << k << ": " << st << "\n" << blocks[k];
  }
  // The last block is the complete example: it validates and equals the shipped file.
  testing_io::TempDir dir;
  absl::StatusOr<v1::SimulationSpec> doc = LoadSpecFile(dir.Write("doc.json", blocks.back()));
  ASSERT_TRUE(doc.ok()) << doc.status();
  absl::StatusOr<v1::SimulationSpec> file = LoadSpecFile(kRoot + "/examples/bonded-pair/spec.json");
  ASSERT_TRUE(file.ok()) << file.status();
  EXPECT_EQ(doc->SerializeAsString(), file->SerializeAsString());
}

TEST(Examples, EveryShippedSpecLoadsAndValidates) {
  int found = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kRoot + "/examples")) {
    const std::string spec = entry.path().string() + "/spec.json";
    if (!std::filesystem::exists(spec)) continue;
    ++found;
    absl::StatusOr<v1::SimulationSpec> loaded = LoadSpecFile(spec);
    EXPECT_TRUE(loaded.ok()) << loaded.status();
  }
  EXPECT_GE(found, 3);  // single-aerogel, coarse-aerogel, bonded-pair
}

}  // namespace
}  // namespace bpmcal
