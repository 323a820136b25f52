#include "common/formats/staged_dir.h"

#include <filesystem>

#include "common/formats/spec_file.h"
#include "gtest/gtest.h"
#include "tests/io/test_files.h"

namespace bpmcal {
namespace {

namespace fs = std::filesystem;
using testing_io::ReadAll;
using testing_io::TempDir;

TEST(StagedDir, CommitMovesTheFolderIntoPlace) {
  TempDir root;
  const std::string out = root.File("out");
  {
    absl::StatusOr<StagedDir> dir = StagedDir::Create(out, false);
    ASSERT_TRUE(dir.ok()) << dir.status();
    ASSERT_TRUE(WriteFileAtomically(dir->path() + "/a.txt", "A").ok());
    EXPECT_FALSE(fs::exists(out));  // nothing visible under the final name before Commit
    ASSERT_TRUE(dir->Commit().ok());
  }
  EXPECT_EQ(ReadAll(out + "/a.txt"), "A");
  EXPECT_EQ(root.Entries(), std::vector<std::string>{"out"});  // no temporaries left
}

TEST(StagedDir, AbandonedOutputLeavesNothingBehind) {
  TempDir root;
  {
    absl::StatusOr<StagedDir> dir = StagedDir::Create(root.File("out"), false);
    ASSERT_TRUE(dir.ok());
    ASSERT_TRUE(WriteFileAtomically(dir->path() + "/half.txt", "half").ok());
  }  // destroyed without Commit, as on an error or Ctrl-C
  EXPECT_TRUE(root.Entries().empty());
}

TEST(StagedDir, ExistingFolderNeedsOverwrite) {
  TempDir root;
  const std::string out = root.File("out");
  fs::create_directory(out);
  ASSERT_TRUE(WriteFileAtomically(out + "/old.txt", "old").ok());
  absl::StatusOr<StagedDir> refused = StagedDir::Create(out, false);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ReadAll(out + "/old.txt"), "old");

  absl::StatusOr<StagedDir> dir = StagedDir::Create(out, true);
  ASSERT_TRUE(dir.ok());
  ASSERT_TRUE(WriteFileAtomically(dir->path() + "/new.txt", "new").ok());
  ASSERT_TRUE(dir->Commit().ok());
  EXPECT_FALSE(fs::exists(out + "/old.txt"));
  EXPECT_EQ(ReadAll(out + "/new.txt"), "new");
  EXPECT_EQ(root.Entries(), std::vector<std::string>{"out"});
}

TEST(StagedDir, EmptyExistingFolderIsReplacedWithoutOverwrite) {
  TempDir root;
  const std::string out = root.File("out");
  fs::create_directory(out);
  absl::StatusOr<StagedDir> dir = StagedDir::Create(out + "/", false);  // trailing slash too
  ASSERT_TRUE(dir.ok()) << dir.status();
  ASSERT_TRUE(WriteFileAtomically(dir->path() + "/x", "x").ok());
  ASSERT_TRUE(dir->Commit().ok());
  EXPECT_EQ(ReadAll(out + "/x"), "x");
}

TEST(StagedDir, MissingParentFoldersAreCreated) {
  TempDir root;
  const std::string out = root.File("a/b/out");
  absl::StatusOr<StagedDir> dir = StagedDir::Create(out, false);
  ASSERT_TRUE(dir.ok()) << dir.status();
  ASSERT_TRUE(dir->Commit().ok());
  EXPECT_TRUE(fs::is_directory(out));
}

}  // namespace
}  // namespace bpmcal
