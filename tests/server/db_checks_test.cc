// Start-up checks of the coordinator (issue 7 items 6 and 8): a database file that cannot be
// written and one with a damaged page are refused (server/store/db_checks.h: exit 3 with a
// clear message); a new database is created 0600; the default per-user Unix socket is 0600
// in a directory no other user controls (server/service/local_socket.h).
//
// Tests run as root, which ignores file modes, so "read-only" is made real with the immutable
// attribute (chattr +i, refused even to root) or, where the filesystem lacks it, a read-only
// bind mount; the test is skipped (saying why) only when neither is possible.
#include "server/store/db_checks.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>

#include "bpmcal/v1/service.grpc.pb.h"
#include "grpcpp/create_channel.h"
#include "gtest/gtest.h"
#include "server/store/sqlite_store.h"
#include "server/store/sqlite_util.h"

namespace bpmcal::server {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

class DbChecksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("bpmcal_db_checks_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "c.db").string();
  }
  void TearDown() override {
    if (immutable_) std::system(("chattr -i '" + db_ + "' 2>/dev/null").c_str());
    if (mounted_) std::system(("umount '" + mount_ + "' 2>/dev/null").c_str());
    fs::remove_all(dir_);
  }

  // A migrated, cleanly closed database (no -wal left).
  void CreateDatabase() {
    auto store = SqliteStore::Open(db_);
    ASSERT_TRUE(store.ok()) << store.status();
  }

  // Runs the coordinator on db; returns its exit status (-1: timeout) and fills stderr_.
  // `serving`, if set, is called once `ready_file` exists (then the coordinator is stopped
  // with SIGTERM).
  int RunCoordinator(const std::string& db, std::vector<std::string> extra = {},
                     const std::string& ready_file = "",
                     const std::function<void()>& serving = nullptr) {
    std::vector<std::string> args = {BPMCAL_COORDINATOR_PATH, "--db", db, "--listen",
                                     "127.0.0.1:0"};
    args.insert(args.end(), extra.begin(), extra.end());
    const std::string err = (dir_ / "stderr").string();
    const pid_t pid = fork();
    if (pid == 0) {
      freopen(err.c_str(), "w", stderr);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    int status = -1;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    bool signalled = false;
    while (std::chrono::steady_clock::now() < end) {
      if (!signalled && !ready_file.empty() && fs::exists(ready_file)) {
        if (serving) serving();
        kill(pid, SIGTERM);
        signalled = true;
      }
      if (waitpid(pid, &status, WNOHANG) == pid) {
        std::ifstream in(err);
        stderr_ = std::string(std::istreambuf_iterator<char>(in), {});
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(milliseconds(10));
    }
    kill(pid, SIGKILL);  // it was serving: the check did not refuse the file
    waitpid(pid, nullptr, 0);
    return -1;
  }

  // Overwrites page `page` (1-based) of db_ with a byte pattern no b-tree page can have.
  void CorruptPage(int page) {
    int64_t page_size = 0, pages = 0;
    {
      auto db = OpenDb(db_, SQLITE_OPEN_READONLY, 1000);
      ASSERT_TRUE(db.ok());
      page_size = *QueryInt(db->get(), "PRAGMA page_size");
      pages = *QueryInt(db->get(), "PRAGMA page_count");
    }
    ASSERT_GT(pages, page) << "the migrated schema should span more pages";
    std::fstream f(db_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp((page - 1) * page_size);
    const std::string garbage(page_size, '\x5a');
    f.write(garbage.data(), garbage.size());
    ASSERT_TRUE(f.good());
  }

  fs::path dir_;
  std::string db_, mount_, stderr_;
  bool immutable_ = false, mounted_ = false;
};

TEST_F(DbChecksTest, ReadOnlyDatabaseIsRefusedWithExitThree) {
  CreateDatabase();
  std::string db = db_;
  if (std::system(("chattr +i '" + db_ + "' 2>/dev/null").c_str()) == 0) {
    immutable_ = true;
  } else {
    mount_ = (dir_ / "ro").string();
    fs::create_directories(mount_);
    if (std::system(("mount --bind '" + dir_.string() + "' '" + mount_ + "' 2>/dev/null && " +
                     "mount -o remount,ro,bind '" + mount_ + "' 2>/dev/null")
                        .c_str()) != 0) {
      GTEST_SKIP() << "neither chattr +i nor a read-only bind mount works here";
    }
    mounted_ = true;
    db = mount_ + "/c.db";
  }
  // Root can still open the file O_RDONLY, so without the check the coordinator would serve
  // and fail every write later as "unreachable".
  EXPECT_EQ(RunCoordinator(db), 3) << stderr_;
  EXPECT_NE(stderr_.find(db + ": the database opened read-only"), std::string::npos) << stderr_;
  // The same through the store API.
  auto store = SqliteStore::Open(db);
  EXPECT_EQ(store.status().code(), absl::StatusCode::kFailedPrecondition) << store.status();
}

TEST_F(DbChecksTest, DamagedPageIsRefusedWithExitThree) {
  CreateDatabase();
  CorruptPage(3);
  EXPECT_EQ(RunCoordinator(db_), 3) << stderr_;
  EXPECT_NE(stderr_.find(db_ + ": PRAGMA quick_check found damage ("), std::string::npos)
      << stderr_;
  EXPECT_NE(stderr_.find(".recover"), std::string::npos) << stderr_;
  EXPECT_EQ(RunCoordinator(db_, {"--db-check", "full"}), 3) << stderr_;
  EXPECT_NE(stderr_.find("PRAGMA integrity_check found damage"), std::string::npos) << stderr_;
  auto store = SqliteStore::Open(db_);
  EXPECT_EQ(store.status().code(), absl::StatusCode::kDataLoss) << store.status();
  EXPECT_EQ(RunCoordinator(db_, {"--db-check", "sometimes"}), 2) << stderr_;  // a usage error
}

TEST_F(DbChecksTest, AHealthyDatabasePassesBothChecks) {
  CreateDatabase();
  auto db = OpenDb(db_, SQLITE_OPEN_READWRITE, 1000);
  ASSERT_TRUE(db.ok());
  EXPECT_TRUE(CheckDatabase(db->get(), db_, DbCheck::kQuick).ok());
  EXPECT_TRUE(CheckDatabase(db->get(), db_, DbCheck::kFull).ok());
}

// Item 8: jobs and artifacts live in the database; on a shared host nobody else may read it.
TEST_F(DbChecksTest, NewDatabaseAndItsWalAreCreatedPrivate) {
  const mode_t old = umask(022);  // a typical login umask would make them 0644
  auto store = SqliteStore::Open(db_);
  umask(old);
  ASSERT_TRUE(store.ok()) << store.status();
  struct stat st;
  ASSERT_EQ(stat(db_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(stat((db_ + "-wal").c_str(), &st), 0) << "WAL file expected while open";
  EXPECT_EQ(st.st_mode & 0777, 0600u);
}

// Item 8: the default address is a per-user Unix socket; connect(2) needs write permission on
// it, so mode 0600 in a 0700 directory keeps every other user out (root aside).
TEST_F(DbChecksTest, UnixSocketIsPrivateAndServes) {
  const std::string sock = (dir_ / "run" / "bpmcal.sock").string();
  bool served = false;
  const int rc = RunCoordinator(db_, {"--listen", "unix:" + sock}, sock, [&] {
    struct stat st;
    ASSERT_EQ(stat(sock.c_str(), &st), 0);
    EXPECT_TRUE(S_ISSOCK(st.st_mode));
    // No permission for group or others: 0700 from the umask at bind(2), 0600 once
    // RestrictSocket ran right after; either keeps every other user out.
    EXPECT_EQ(st.st_mode & 077, 0u) << std::oct << (st.st_mode & 0777);
    ASSERT_EQ(stat((dir_ / "run").c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0700u);
    auto stub = v1::CalibrationService::NewStub(
        grpc::CreateChannel("unix:" + sock, grpc::InsecureChannelCredentials()));
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::ListJobsResponse jobs;
    const grpc::Status s = stub->ListJobs(&ctx, {}, &jobs);
    EXPECT_TRUE(s.ok()) << s.error_message();  // the owner needs no token
    served = true;
  });
  EXPECT_EQ(rc, 0) << stderr_;
  EXPECT_TRUE(served) << stderr_;
}

// A socket directory another user owns could hold their socket instead of ours: refused.
TEST_F(DbChecksTest, SocketDirectoryOfAnotherUserIsRefused) {
  const fs::path other = dir_ / "other";
  fs::create_directories(other);
  if (geteuid() != 0 || chown(other.c_str(), 65534, 65534) != 0) {
    GTEST_SKIP() << "needs root to give a directory to another user";
  }
  EXPECT_EQ(RunCoordinator(db_, {"--listen", "unix:" + (other / "s.sock").string()}), 1) << stderr_;
  EXPECT_NE(stderr_.find("belongs to another user"), std::string::npos) << stderr_;
}

}  // namespace
}  // namespace bpmcal::server
