// The metrics building blocks: histogram buckets, the text format, the HTTP responder, and the
// queue's statistics under a fake clock. Expected values are worked out by hand next to each.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "common/metrics/http_server.h"
#include "common/metrics/metrics.h"
#include "gtest/gtest.h"
#include "server/queue/job_queue.h"
#include "tests/server/memory_store.h"

namespace bpmcal {
namespace {

TEST(HistogramTest, BucketsAreCumulativeAndUpperBoundsInclusive) {
  metrics::Histogram h({1.0, 2.0});
  for (double v : {0.5, 1.0, 1.5, 5.0, std::nan("")}) h.Observe(v);
  const metrics::Histogram::Snapshot s = h.Read();
  // le=1: 0.5 and 1.0 (Prometheus buckets are "<="); le=2: + 1.5; +Inf: + 5.0; NaN ignored.
  EXPECT_EQ(s.cumulative, (std::vector<uint64_t>{2, 3}));
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.sum, 8.0);  // 0.5 + 1 + 1.5 + 5
}

TEST(TextWriterTest, FormatsFamiliesSamplesAndEscapes) {
  EXPECT_EQ(metrics::FormatValue(0.1), "0.1");  // shortest round trip, not 0.10000000000000001
  EXPECT_EQ(metrics::FormatValue(3.0), "3");
  EXPECT_EQ(metrics::FormatValue(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(metrics::FormatValue(std::nan("")), "NaN");
  metrics::TextWriter w;
  w.Family("x_total", "counter", "a \\ help\nline");
  w.Sample("x_total", 2, {{"k", "a\"b\\c\nd"}});
  EXPECT_EQ(w.text(),
            "# HELP x_total a \\\\ help\\nline\n# TYPE x_total counter\n"
            "x_total{k=\"a\\\"b\\\\c\\nd\"} 2\n");
  metrics::Histogram h({0.5});
  h.Observe(0.25);
  metrics::TextWriter hw;
  hw.HistogramSamples("lat", h.Read());
  EXPECT_EQ(hw.text(),
            "lat_bucket{le=\"0.5\"} 1\nlat_bucket{le=\"+Inf\"} 1\nlat_sum 0.25\nlat_count 1\n");
}

// One HTTP exchange over loopback: sends `request`, returns everything the server wrote.
std::string Exchange(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return "connect failed";
  }
  send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

TEST(HttpServerTest, AnswersGetMetricsOnly) {
  int scrapes = 0;
  auto server = metrics::HttpServer::Start("127.0.0.1:0", [&scrapes] {
    ++scrapes;
    return std::string("up 1\n");
  });
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->port();
  ASSERT_GT(port, 0);
  const std::string ok = Exchange(port, "GET /metrics?debug=1 HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(ok.rfind("HTTP/1.0 200 OK\r\n", 0), 0u) << ok;
  EXPECT_NE(ok.find("Content-Type: text/plain; version=0.0.4"), std::string::npos) << ok;
  EXPECT_NE(ok.find("Content-Length: 5\r\n"), std::string::npos) << ok;
  EXPECT_EQ(ok.substr(ok.size() - 5), "up 1\n");
  EXPECT_EQ(Exchange(port, "GET / HTTP/1.0\r\n\r\n").rfind("HTTP/1.0 404", 0), 0u);
  EXPECT_EQ(Exchange(port, "POST /metrics HTTP/1.0\r\n\r\n").rfind("HTTP/1.0 405", 0), 0u);
  EXPECT_EQ(scrapes, 1);  // only the GET /metrics rendered
}

TEST(HttpServerTest, RefusesBadAndTakenAddresses) {
  EXPECT_EQ(metrics::HttpServer::Start("9740", [] { return std::string(); }).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      metrics::HttpServer::Start("127.0.0.1:99999", [] { return std::string(); }).status().code(),
      absl::StatusCode::kInvalidArgument);
  auto first = metrics::HttpServer::Start("127.0.0.1:0", [] { return std::string(); });
  ASSERT_TRUE(first.ok());
  auto second = metrics::HttpServer::Start(absl::StrCat("127.0.0.1:", (*first)->port()),
                                           [] { return std::string(); });
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
}

TEST(QueueStatsTest, CountsTransitionsAndDispatchLatency) {
  server::testing::MemoryStore store;
  server::FakeClock clock(1'700'000'000'000);
  server::QueueOptions o;
  o.lease_ms = 1000;
  o.default_max_attempts = 2;
  auto queue = server::JobQueue::Create(&store, &clock, o);
  ASSERT_TRUE(queue.ok()) << queue.status();
  server::WorkerRecord w;
  w.id = "w";
  w.capabilities.set_backend(v1::BACKEND_CPU);
  w.capabilities.set_max_batch(1);
  ASSERT_TRUE((*queue)->RegisterWorker(w).ok());
  for (int i = 0; i < 2; ++i) {
    server::NewJob j;
    j.name = "t";
    ASSERT_TRUE((*queue)->Submit(j).ok());
  }
  clock.AdvanceMs(250);
  auto grants = (*queue)->Acquire("w", 1, 0);
  ASSERT_TRUE(grants.ok() && grants->size() == 1);
  server::QueueStats s = (*queue)->GetStats();
  EXPECT_EQ(s.submitted, 2u);
  EXPECT_EQ(s.started, 1u);
  EXPECT_EQ(s.queued, 1);
  EXPECT_EQ(s.leased, 1);
  EXPECT_EQ(s.workers_alive, 1);
  EXPECT_EQ(s.dispatch_seconds.count, 1u);
  EXPECT_DOUBLE_EQ(s.dispatch_seconds.sum, 0.25);  // queued at t0, leased at t0 + 250 ms
  // The lease (1000 ms) runs out: attempt 1 of 2 -> back to QUEUED. 2001 ms after the last
  // sign of life the worker is no longer alive either (alive = seen within one lease).
  clock.AdvanceMs(2001);
  EXPECT_EQ((*queue)->ExpireLeases(), 1);
  s = (*queue)->GetStats();
  EXPECT_EQ(s.leases_expired, 1u);
  EXPECT_EQ(s.requeued, 1u);
  EXPECT_EQ(s.queued, 2);
  EXPECT_EQ(s.leased, 0);
  EXPECT_EQ(s.workers_alive, 0);
  EXPECT_EQ(s.workers_known, 1);
  EXPECT_EQ(s.succeeded + s.failed + s.cancelled, 0u);
}

}  // namespace
}  // namespace bpmcal
