// SqliteStore and the migration runner on real SQLite files in a temporary directory.
#include "server/store/sqlite_store.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "gtest/gtest.h"
#include "server/queue/clock.h"
#include "server/queue/job_queue.h"
#include "server/store/migrations.h"
#include "tests/testing/temp_dir.h"

namespace bpmcal::server {
namespace {

namespace fs = std::filesystem;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = tmp_.path(); }

  std::string Path(const std::string& name) { return (dir_ / name).string(); }

  // Runs a one-integer query on a separate connection (what a person's sqlite3 shell sees).
  int64_t Query(const std::string& path, const char* sql) {
    auto db = OpenDb(path, SQLITE_OPEN_READONLY, 1000);
    EXPECT_TRUE(db.ok()) << db.status();
    auto v = QueryInt(db->get(), sql);
    EXPECT_TRUE(v.ok()) << v.status() << " for " << sql;
    return v.ok() ? *v : -1;
  }

  static JobRecord NewJobRecord(int64_t seq) {
    JobRecord j;
    j.seq = seq;
    j.id = "job-" + std::to_string(seq);
    j.created_ms = j.updated_ms = 1000 + seq;
    return j;
  }

  test_util::TempDir tmp_{"bpmcal-store-test"};  // removed with its files after the test
  fs::path dir_;
};

const int kNewest = EmbeddedMigrations().back().version;

TEST_F(StoreTest, EmbeddedMigrationsIncreaseFromOne) {
  ASSERT_GE(kNewest, 2);  // 0001_init.sql, 0002_views.sql at least
  // From 1, strictly increasing (a number handed to a branch that never used it stays a hole).
  EXPECT_EQ(EmbeddedMigrations().front().version, 1);
  for (size_t i = 1; i < EmbeddedMigrations().size(); ++i)
    EXPECT_GT(EmbeddedMigrations()[i].version, EmbeddedMigrations()[i - 1].version);
  EXPECT_STREQ(EmbeddedMigrations()[0].name, "0001_init.sql");
}

TEST_F(StoreTest, MigratesAnEmptyFileToTheNewestVersion) {
  const std::string path = Path("new.db");
  {
    auto store = SqliteStore::Open(path);
    ASSERT_TRUE(store.ok()) << store.status();
    EXPECT_EQ((*store)->schema_version(), kNewest);
  }
  EXPECT_EQ(Query(path, "PRAGMA user_version"), kNewest);
  // Tables of 0001 and the views of 0002 exist; WAL mode persisted in the file.
  EXPECT_EQ(Query(path,
                  "SELECT count(*) FROM sqlite_master WHERE name IN ('jobs', 'results', "
                  "'curve_points', 'artifacts', 'workers', 'events', 'campaigns', "
                  "'experiments', 'trials', 'jobs_view', 'workers_view')"),
            11);
  EXPECT_EQ(Query(path, "SELECT count(*) FROM pragma_journal_mode WHERE journal_mode = 'wal'"), 1);
  // Re-opening is a no-op: still the newest version, nothing re-applied.
  auto again = SqliteStore::Open(path);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ((*again)->schema_version(), kNewest);
}

TEST_F(StoreTest, UpgradesTheCheckedInV1Fixture) {
  const std::string path = Path("v1.db");
  fs::copy_file(std::string(BPMCAL_FIXTURES_DIR) + "/v1.db", path);
  ASSERT_EQ(Query(path, "PRAGMA user_version"), 1);
  auto store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok()) << store.status();
  EXPECT_EQ((*store)->schema_version(), kNewest);
  // The fixture's rows survive the upgrade and are visible through the 0002 views.
  EXPECT_EQ(Query(path, "SELECT count(*) FROM jobs"), 2);
  EXPECT_EQ(Query(path,
                  "SELECT steps FROM jobs_view WHERE id = 'job-000001' AND "
                  "state = 'SUCCEEDED' AND stop_reason = 'time'"),
            42);
  auto seq = (*store)->MaxJobSeq();
  ASSERT_TRUE(seq.ok());
  EXPECT_EQ(*seq, 2);
  // Its LEASED job (lease expired in 2001) is requeued by a queue on the upgraded store.
  SystemClock clock;
  auto queue = JobQueue::Create(store->get(), &clock, QueueOptions{});
  ASSERT_TRUE(queue.ok()) << queue.status();
  EXPECT_EQ((*queue)->ExpireLeases(), 1);
  queue->reset();  // waits for nothing; the store drains the batch at close
  store->reset();
  EXPECT_EQ(Query(path, "SELECT state FROM jobs WHERE id = 'job-000002'"), v1::JOB_STATE_QUEUED);
}

TEST_F(StoreTest, RefusesASchemaNewerThanItKnows) {
  const std::string path = Path("future.db");
  {
    auto db = OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, 1000);
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(Exec(db->get(), "PRAGMA user_version = 999").ok());
  }
  auto store = SqliteStore::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(store.status().message().find("999 is newer"), std::string::npos) << store.status();
  EXPECT_EQ(Query(path, "PRAGMA user_version"), 999);  // untouched
}

TEST_F(StoreTest, AFailingMigrationIsRolledBackWhole) {
  const std::string path = Path("bad.db");
  auto db = OpenDb(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, 1000);
  ASSERT_TRUE(db.ok());
  const Migration migrations[] = {
      {1, "0001_a.sql", "CREATE TABLE a (x);"},
      {2, "0002_bad.sql", "CREATE TABLE b (x); INSERT INTO no_such_table VALUES (1);"},
  };
  auto v = ApplyMigrations(db->get(), migrations);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("0002_bad.sql"), std::string::npos) << v.status();
  EXPECT_EQ(*QueryInt(db->get(), "PRAGMA user_version"), 1);  // step 1 kept, step 2 undone
  EXPECT_EQ(*QueryInt(db->get(), "SELECT count(*) FROM sqlite_master WHERE name = 'b'"), 0);
}

TEST_F(StoreTest, GroupCommitAppliesQueuedBatchesTogether) {
  const std::string path = Path("group.db");
  auto store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok());
  constexpr int kBatches = 200;
  std::vector<std::shared_future<absl::Status>> done;
  for (int i = 1; i <= kBatches; ++i) {
    WriteBatch b;
    b.mutations.push_back(InsertJob{NewJobRecord(i), "spec"});
    done.push_back((*store)->Submit(std::move(b)));
  }
  for (auto& f : done) EXPECT_TRUE(f.get().ok()) << f.get();
  const auto stats = (*store)->GetWriteStats();
  EXPECT_EQ(stats.batches, static_cast<uint64_t>(kBatches));
  // Submitting takes microseconds, an fsynced commit ~0.2 ms: the writer must have found many
  // batches waiting. One group per batch would mean no grouping at all.
  EXPECT_LT(stats.groups, static_cast<uint64_t>(kBatches / 2));
  store->reset();
  EXPECT_EQ(Query(path, "SELECT count(*) FROM jobs"), kBatches);
}

TEST_F(StoreTest, CheckpointsRunInTheBackground) {
  const std::string path = Path("checkpoint.db");
  auto store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok());
  // 150 jobs x 32 KiB specs = 4.8 MB = ~1200 WAL pages of 4 KiB, past the 1000-page trigger.
  const std::string spec(32 << 10, 's');
  for (int i = 1; i <= 150; ++i) {
    WriteBatch b;
    b.mutations.push_back(InsertJob{NewJobRecord(i), spec});
    ASSERT_TRUE((*store)->Submit(std::move(b)).get().ok());
  }
  for (int i = 0; i < 500 && (*store)->GetWriteStats().checkpoints == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GE((*store)->GetWriteStats().checkpoints, 1u);
  store->reset();
  EXPECT_EQ(Query(path, "SELECT count(*) FROM jobs"), 150);
}

// Issue 7 item 7: the -wal file is bounded (it grew to 1.47 GB because the background
// checkpoints never ran: the checkpointer's connection was not attached to the WAL). Limit
// 4 MiB; 48 batches of 512 KiB = 24 MiB written while a reader thread queries in a loop. While
// readers overlap without a gap SQLite cannot restart the WAL, so how large it gets meanwhile
// depends on scheduling (on a loaded machine it held all 24 MiB) and is only printed. What
// holds on any machine: once the readers stop, a TRUNCATE checkpoint brings it back within the
// limit (plus one batch), waited for with a generous deadline; without working checkpoints it
// never does.
TEST_F(StoreTest, WalStaysBoundedUnderSteadyWritesAndReads) {
  const std::string path = Path("wal.db");
  StoreOptions options;
  options.wal_limit_bytes = 4 << 20;
  auto store = SqliteStore::Open(path, options);
  ASSERT_TRUE(store.ok()) << store.status();
  std::atomic<bool> stop{false};
  std::thread reader([&] {
    while (!stop.load()) (void)(*store)->MaxJobSeq();
  });
  const std::string spec(512 << 10, 's');
  auto wal_size = [&] {
    std::error_code ec;
    const uintmax_t wal = fs::file_size(path + "-wal", ec);
    return ec ? uintmax_t{0} : wal;
  };
  uintmax_t max_wal = 0;
  int next = 1;
  auto write_one = [&] {
    WriteBatch b;
    b.mutations.push_back(InsertJob{NewJobRecord(next++), spec});
    return (*store)->Submit(std::move(b)).get();
  };
  for (int i = 0; i < 48; ++i) {
    ASSERT_TRUE(write_one().ok());
    max_wal = std::max(max_wal, wal_size());
  }
  stop = true;
  reader.join();
  std::printf("largest -wal seen while reading: %ju bytes\n", max_wal);
  // Without readers every commit that finds the WAL past its limit gets a TRUNCATE checkpoint.
  bool bounded = false;
  for (int i = 0; i < 600 && !bounded; ++i) {  // up to 60 s
    bounded = (*store)->GetWriteStats().truncations >= 1 &&
              wal_size() <= (uintmax_t{4} << 20) + spec.size();
    if (!bounded) {
      if (i % 50 == 0) ASSERT_TRUE(write_one().ok());  // a commit, to trigger the checkpointer
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  EXPECT_TRUE(bounded) << "truncations " << (*store)->GetWriteStats().truncations << ", -wal "
                       << wal_size() << " bytes";
  store->reset();
  EXPECT_EQ(Query(path, "SELECT count(*) FROM jobs"), next - 1);
}

TEST_F(StoreTest, AFailingBatchDoesNotSpoilItsGroup) {
  const std::string path = Path("savepoint.db");
  auto store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok());
  WriteBatch a, dup, b;
  a.mutations.push_back(InsertJob{NewJobRecord(1), "s"});
  dup.mutations.push_back(InsertJob{NewJobRecord(2), "s"});
  dup.mutations.push_back(InsertJob{NewJobRecord(1), "s"});  // primary key clash: all of dup fails
  b.mutations.push_back(InsertJob{NewJobRecord(3), "s"});
  auto fa = (*store)->Submit(std::move(a));
  auto fd = (*store)->Submit(std::move(dup));
  auto fb = (*store)->Submit(std::move(b));
  EXPECT_TRUE(fa.get().ok());
  EXPECT_FALSE(fd.get().ok());
  EXPECT_TRUE(fb.get().ok());
  store->reset();
  EXPECT_EQ(Query(path, "SELECT count(*) FROM jobs"), 2);  // job-1 and job-3; job-2 rolled back
  EXPECT_EQ(Query(path, "SELECT count(*) FROM jobs WHERE id = 'job-2'"), 0);
}

TEST_F(StoreTest, ResultsAreRecordedOnceWithTheirCurve) {
  const std::string path = Path("results.db");
  auto store = SqliteStore::Open(path);
  ASSERT_TRUE(store.ok());
  WriteBatch insert;
  insert.mutations.push_back(InsertJob{NewJobRecord(1), "s"});
  ASSERT_TRUE((*store)->Submit(std::move(insert)).get().ok());
  auto result = std::make_shared<v1::SimulationResult>();
  for (int i = 0; i < 3; ++i) result->add_curve()->set_piston_force_n(0.5 * i);
  result->mutable_facts()->set_steps(1234);
  for (int k = 0; k < 2; ++k) {
    WriteBatch b;
    b.mutations.push_back(
        InsertResult{"job-1", "job-1/aa", result, result->SerializeAsString(), 5});
    absl::Status s = (*store)->Submit(std::move(b)).get();
    EXPECT_EQ(s.ok(), k == 0) << s;  // the second insert violates results.job_id UNIQUE
  }
  auto stored = (*store)->GetResult("job-1");
  ASSERT_TRUE(stored.ok());
  v1::SimulationResult back;
  ASSERT_TRUE(back.ParseFromString(stored->result_blob));
  EXPECT_EQ(back.facts().steps(), 1234u);
  EXPECT_EQ((*store)->GetResult("job-2").status().code(), absl::StatusCode::kNotFound);
  store->reset();
  EXPECT_EQ(Query(path, "SELECT count(*) FROM results"), 1);
  EXPECT_EQ(Query(path, "SELECT count(*) FROM curve_points WHERE job_id = 'job-1'"), 3);
  EXPECT_EQ(Query(path, "SELECT count(*) FROM pragma_integrity_check WHERE integrity_check = 'ok'"),
            1);
}

}  // namespace
}  // namespace bpmcal::server
