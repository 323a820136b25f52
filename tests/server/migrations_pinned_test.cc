// Migrations are append-only (docs/architecture.md): a released file is never edited, because a
// database already past its version never runs it again. These tests pin every released
// migration's sha256 and upgrade a database built at version 2 (the released 0002 with its old
// jobs_view) to the newest schema.
#include <openssl/sha.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "server/store/migrations.h"
#include "server/store/sqlite_util.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal::server {
namespace {

namespace fs = std::filesystem;

// Every released migration and the sha256 of its file (sha256sum migrations/*.sql). A new
// migration adds its row here when it is released; editing a pinned file fails this test —
// put the change in a new migration instead.
const std::map<std::string, std::string> kReleased = {
    {"0001_init.sql", "0b2603b6112cae2d5e76e5a2849f12837572596afadae47ec8c8b77f33a2b3be"},
    {"0002_views.sql", "d6c7b93de6979868889eee442880fadbc84e7a8ead63532d40f313b11424ffdb"},
    {"0003_jobs_view_lease_expiry.sql",
     "a5473a5a6002e377bf165f2c4b5db7b902d848f7ae052ae51ad0912d3f5d1975"},
    {"0004_campaigns.sql", "f5363bcfbbbd13ecf4820c41a8c509bcee40e00c542fb60c64d676ca8ecee66d"},
    {"0008_job_artifacts.sql", "bc2e0b3921bbd91126e6d9a6f819ebcfd5ef16f03408698ba25ddb58171765cf"},
    {"0009_campaign_beds.sql", "59a3d2928cf4a43c2cfb5914f00e36643ec94f874d6430de45baea9777dbc479"},
};

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), digest);
  std::string hex;
  for (unsigned char c : digest) hex += absl::StrFormat("%02x", c);
  return hex;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MigrationsPinned, EveryMigrationFileIsPinnedAndUnchanged) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(BPMCAL_MIGRATIONS_DIR)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".sql") continue;
    ++files;
    auto pinned = kReleased.find(name);
    ASSERT_NE(pinned, kReleased.end())
        << "migrations/" << name << " is not pinned: add {\"" << name << "\", \""
        << Sha256Hex(ReadFile(entry.path())) << "\"} to kReleased in " << __FILE__;
    EXPECT_EQ(Sha256Hex(ReadFile(entry.path())), pinned->second)
        << "migrations/" << name << " was edited after release; restore it and put the change "
        << "in a new migration";
  }
  EXPECT_EQ(files, static_cast<int>(kReleased.size())) << "a pinned migration file is missing";
}

TEST(MigrationsPinned, TheEmbeddedScriptsAreTheFiles) {
  // The coordinator runs what embed_migrations.cmake compiled in; it must be the pinned text.
  for (const Migration& m : EmbeddedMigrations()) {
    auto pinned = kReleased.find(m.name);
    ASSERT_NE(pinned, kReleased.end()) << m.name;
    EXPECT_EQ(Sha256Hex(m.sql), pinned->second) << m.name;
  }
}

// jobs_view's lease_expires_utc for `id` ("" when NULL).
std::string LeaseExpiry(sqlite3* db, const std::string& id) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, "SELECT lease_expires_utc FROM jobs_view WHERE id = ?", -1, &st,
                               nullptr),
            SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_bind_text(st, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  std::string out = "<no row>";
  if (sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* text = sqlite3_column_text(st, 0);
    out = text ? reinterpret_cast<const char*>(text) : "";
  }
  sqlite3_finalize(st);
  return out;
}

TEST(MigrationsPinned, AVersion2DatabaseGetsTheFixedJobsView) {
  test_util::TempDir dir("bpmcal-migrations-test");
  auto db = OpenDb(dir.File("v2.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, 1000);
  ASSERT_TRUE(db.ok()) << db.status();
  const std::span<const Migration> all = EmbeddedMigrations();
  ASSERT_GE(all.size(), 3u);
  auto v2 = ApplyMigrations(db->get(), all.first(2));  // released 0001 + 0002: the old view
  ASSERT_TRUE(v2.ok()) << v2.status();
  ASSERT_EQ(*v2, 2);
  // A finished job that kept its last lease's expiry, and a live lease (2 = LEASED).
  ASSERT_TRUE(Exec(db->get(),
                   "INSERT INTO jobs (id, seq, spec, state, max_attempts, lease_expires_ms, "
                   "created_ms, updated_ms) VALUES "
                   "('done', 1, x'', 3, 3, 86400000, 0, 0), "
                   "('live', 2, x'', 2, 3, 172800000, 0, 0)")
                  .ok());
  EXPECT_EQ(LeaseExpiry(db->get(), "done"), "1970-01-02 00:00:00");  // the old view's defect

  auto newest = ApplyMigrations(db->get(), all);
  ASSERT_TRUE(newest.ok()) << newest.status();
  EXPECT_EQ(*newest, all.back().version);
  EXPECT_EQ(LeaseExpiry(db->get(), "done"), "");  // NULL: no live lease
  EXPECT_EQ(LeaseExpiry(db->get(), "live"), "1970-01-03 00:00:00");
}

}  // namespace
}  // namespace bpmcal::server
