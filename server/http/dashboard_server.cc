#include "server/http/dashboard_server.h"

#include <httplib.h>

#include <functional>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/metrics/http_server.h"
#include "server/flags.h"
#include "server/http/assets.h"
#include "server/http/campaign_json.h"
#include "server/http/event_stream.h"
#include "server/http/json_writer.h"
#include "server/http/pool_json.h"
#include "spdlog/spdlog.h"

namespace bpmcal::server::http {
namespace {

using Event = StreamEvent;

bool FinalCampaign(v1::CampaignState s) {
  return s == v1::CAMPAIGN_STATE_SUCCEEDED || s == v1::CAMPAIGN_STATE_FAILED ||
         s == v1::CAMPAIGN_STATE_CANCELLED;
}

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void SecurityHeaders(httplib::Response& res) {
  // Every asset is ours: nothing may load from elsewhere (offline-first, and no injected
  // script runs); the pages are not framed; no referrer leaks a campaign id.
  res.set_header("Content-Security-Policy",
                 "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("Cache-Control", "no-store");
}

void ErrorReply(httplib::Response& res, const absl::Status& s) {
  res.status = HttpStatusOf(s);
  JsonWriter w;
  w.BeginObject();
  w.Field("error", std::string(s.message()));
  w.EndObject();
  res.set_content(w.str(), "application/json");
}

void JsonReply(httplib::Response& res, const absl::StatusOr<std::string>& body) {
  if (!body.ok()) return ErrorReply(res, body.status());
  res.set_content(*body, "application/json");
}

}  // namespace

absl::StatusOr<std::unique_ptr<DashboardServer>> DashboardServer::Start(
    DashboardOptions options, campaign::CampaignEngine* engine, JobQueue* queue, ReadStore* store) {
  std::string host, port_text;
  if (absl::Status s = metrics::SplitHostPort(options.listen, &host, &port_text); !s.ok()) {
    return s;
  }
  int port = 0;
  (void)absl::SimpleAtoi(port_text, &port);  // checked by SplitHostPort
  if (host.empty()) host = "0.0.0.0";
  std::unique_ptr<DashboardServer> d(new DashboardServer());
  d->options_ = std::move(options);
  d->engine_ = engine;
  d->queue_ = queue;
  d->store_ = store;
  d->server_ = std::make_unique<httplib::Server>();
  d->server_->new_task_queue = [] { return new httplib::ThreadPool(kThreads); };
  // An idle keep-alive connection holds a pool thread; give it back soon.
  d->server_->set_keep_alive_timeout(2);
  d->Routes();
  d->port_ = port == 0 ? d->server_->bind_to_any_port(host) : port;
  if (d->port_ <= 0 || (port != 0 && !d->server_->bind_to_port(host, port))) {
    return absl::UnavailableError(absl::StrCat("cannot listen on ", d->options_.listen));
  }
  httplib::Server* svr = d->server_.get();
  d->thread_ = std::thread([svr] { svr->listen_after_bind(); });
  return d;
}

DashboardServer::~DashboardServer() { Stop(); }

void DashboardServer::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  cv_.notify_all();
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

bool DashboardServer::Stopping() {
  std::lock_guard<std::mutex> lock(mu_);
  return stopping_;
}

bool DashboardServer::WaitFor(std::chrono::milliseconds d) {
  std::unique_lock<std::mutex> lock(mu_);
  return !cv_.wait_for(lock, d, [this] { return stopping_; });
}

void DashboardServer::Routes() {
  httplib::Server& s = *server_;
  const HttpTokens& tokens = options_.tokens;
  const bool anonymous = tokens.client.empty() && tokens.view.empty();

  // Admission of every request: with no token at all (loopback only), a Host that is not a
  // loopback name is refused, so a web page elsewhere cannot reach this port through DNS
  // rebinding; then the role check of http_auth.h.
  auto admit = [&tokens, anonymous](const httplib::Request& req, httplib::Response& res,
                                    Access access) {
    SecurityHeaders(res);
    if (anonymous && !IsLoopbackAddress(req.get_header_value("Host"))) {
      ErrorReply(res, absl::PermissionDeniedError(
                          "Host is not a loopback name (configure a token to serve others)"));
      return false;
    }
    absl::Status ok = AuthorizeHttp(tokens, req.get_header_value("Authorization"), access);
    if (!ok.ok()) {
      ErrorReply(res, ok);
      return false;
    }
    return true;
  };

  // Pages: one shell; app.js renders the page the path names.
  auto page = [anonymous](const httplib::Request& req, httplib::Response& res) {
    SecurityHeaders(res);
    if (anonymous && !IsLoopbackAddress(req.get_header_value("Host"))) {
      return ErrorReply(res, absl::PermissionDeniedError("Host is not a loopback name"));
    }
    // The shell holds no data: it is served without a token; its data requests carry one.
    const Asset* a = FindAsset("index.html");
    res.set_content(std::string(a->body), std::string(a->content_type));
  };
  for (const char* p :
       {"/", "/campaigns", R"(/campaigns/[A-Za-z0-9_.-]+)", "/pool", R"(/jobs/[A-Za-z0-9_.-]+)"}) {
    s.Get(p, page);
  }
  s.Get(R"(/assets/([A-Za-z0-9_.-]+))", [](const httplib::Request& req, httplib::Response& res) {
    SecurityHeaders(res);
    const Asset* a = FindAsset(req.matches[1].str());
    if (a == nullptr || a->name == "index.html") {
      res.status = 404;
      return;
    }
    res.set_content(std::string(a->body), std::string(a->content_type));
  });

  // JSON.
  s.Get("/api/campaigns", [this, admit](const httplib::Request& req, httplib::Response& res) {
    if (!admit(req, res, Access::kRead)) return;
    JsonReply(res, CampaignsJson(*engine_, queue_->GetStats().workers_alive));
  });
  s.Get(R"(/api/campaigns/([A-Za-z0-9_.-]+))", [this, admit](const httplib::Request& req,
                                                             httplib::Response& res) {
    if (!admit(req, res, Access::kRead)) return;
    JsonReply(res, CampaignJson(*engine_, req.matches[1].str(), queue_->GetStats().workers_alive));
  });
  s.Get(R"(/api/campaigns/([A-Za-z0-9_.-]+)/trials/([0-9]{1,9}))",
        [this, admit](const httplib::Request& req, httplib::Response& res) {
          if (!admit(req, res, Access::kRead)) return;
          uint32_t seq = 0;
          (void)absl::SimpleAtoi(req.matches[2].str(), &seq);  // digits only (the pattern)
          JsonReply(res, TrialJson(*engine_, req.matches[1].str(), seq));
        });
  s.Get("/api/pool", [this, admit](const httplib::Request& req, httplib::Response& res) {
    if (!admit(req, res, Access::kRead)) return;
    JsonReply(res, PoolJson(*queue_, *store_, NowMs()));
  });
  s.Get(R"(/api/jobs/([A-Za-z0-9_.-]+))",
        [this, admit](const httplib::Request& req, httplib::Response& res) {
          if (!admit(req, res, Access::kRead)) return;
          JsonReply(res, JobJson(*store_, req.matches[1].str()));
        });

  // Actions: the client role (http_auth.h), whatever the page shows. A cross-site form or
  // script cannot send them: they need the Authorization header (when a client token is set)
  // and an Origin, if sent, of this very host.
  s.Post(R"(/api/campaigns/([A-Za-z0-9_.-]+)/(pause|resume|cancel))",
         [this, admit](const httplib::Request& req, httplib::Response& res) {
           if (!admit(req, res, Access::kAction)) return;
           const std::string origin = req.get_header_value("Origin");
           if (!origin.empty() && origin != "http://" + req.get_header_value("Host")) {
             return ErrorReply(res, absl::PermissionDeniedError("cross-origin action refused"));
           }
           const std::string id = req.matches[1].str(), what = req.matches[2].str();
           absl::StatusOr<v1::Campaign> c = what == "pause"    ? engine_->Pause(id)
                                            : what == "resume" ? engine_->Resume(id)
                                                               : engine_->Cancel(id);
           if (!c.ok()) return ErrorReply(res, c.status());
           spdlog::info("event=dashboard_action action={} campaign={} state={}", what, id,
                        EnumWord(v1::CampaignState_Name(c->state()), "CAMPAIGN_STATE_"));
           JsonWriter w;
           w.BeginObject();
           w.Field("id", id);
           w.Field("state", EnumWord(v1::CampaignState_Name(c->state()), "CAMPAIGN_STATE_"));
           w.EndObject();
           res.set_content(w.str(), "application/json");
         });

  // Event streams (event_stream.h); every wait also ends at Stop().
  auto stream = [this](httplib::Response& res, std::function<absl::StatusOr<Event>()> make,
                       std::function<bool()> wait) {
    ServeEvents(res, std::move(make), [this, wait] { return wait() && !Stopping(); });
  };
  const auto poll = options_.poll;
  s.Get("/api/stream/campaigns", [this, admit, stream, poll](const httplib::Request& req,
                                                             httplib::Response& res) {
    if (!admit(req, res, Access::kRead)) return;
    stream(
        res,
        [this]() -> absl::StatusOr<Event> {
          absl::StatusOr<std::string> j = CampaignsJson(*engine_, queue_->GetStats().workers_alive);
          if (!j.ok()) return j.status();
          return Event{*j, false};
        },
        [this, poll] { return WaitFor(poll); });
  });
  s.Get("/api/stream/pool",
        [this, admit, stream, poll](const httplib::Request& req, httplib::Response& res) {
          if (!admit(req, res, Access::kRead)) return;
          stream(
              res,
              [this]() -> absl::StatusOr<Event> {
                absl::StatusOr<std::string> j = PoolJson(*queue_, *store_, NowMs());
                if (!j.ok()) return j.status();
                return Event{*j, false};
              },
              [this, poll] { return WaitFor(poll); });
        });
  s.Get(R"(/api/stream/campaigns/([A-Za-z0-9_.-]+))",
        [this, admit, stream](const httplib::Request& req, httplib::Response& res) {
          if (!admit(req, res, Access::kRead)) return;
          const std::string id = req.matches[1].str();
          auto seen = std::make_shared<uint64_t>(0);
          stream(
              res,
              [this, id, seen]() -> absl::StatusOr<Event> {
                // The version first: a change after it is seen by the next wait.
                *seen = engine_->WaitChange(id, *seen, std::chrono::milliseconds(0));
                absl::StatusOr<v1::Campaign> c = engine_->Get(id, false);
                if (!c.ok()) return c.status();
                absl::StatusOr<std::string> j =
                    CampaignJson(*engine_, id, queue_->GetStats().workers_alive);
                if (!j.ok()) return j.status();
                return Event{*j, FinalCampaign(c->state())};
              },
              [this, id, seen] {
                // Wakes on the campaign's own change notification (a trial recorded, a state
                // change), at the latest after a second (ETA and running trials move too).
                engine_->WaitChange(id, *seen, std::chrono::milliseconds(1000));
                return !engine_->IsShutdown();
              });
        });
  s.Get(R"(/api/stream/jobs/([A-Za-z0-9_.-]+))",
        [this, admit, stream, poll](const httplib::Request& req, httplib::Response& res) {
          if (!admit(req, res, Access::kRead)) return;
          const std::string id = req.matches[1].str();
          stream(
              res,
              [this, id]() -> absl::StatusOr<Event> {
                absl::StatusOr<std::optional<JobRecord>> rec = store_->FindJob(id);
                if (!rec.ok()) return rec.status();
                if (!rec->has_value()) return absl::NotFoundError("job '" + id + "' not found");
                const v1::JobState st = (*rec)->state;
                absl::StatusOr<std::string> j = JobJson(*store_, id);
                if (!j.ok()) return j.status();
                return Event{*j, st != v1::JOB_STATE_QUEUED && st != v1::JOB_STATE_LEASED};
              },
              [this, poll] { return WaitFor(poll); });
        });
}

}  // namespace bpmcal::server::http
