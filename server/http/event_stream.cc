#include "server/http/event_stream.h"

#include <httplib.h>

#include <memory>

#include "absl/strings/str_cat.h"
#include "server/http/json_writer.h"

namespace bpmcal::server::http {

std::string EventChunk(const absl::StatusOr<StreamEvent>& e, std::string* last) {
  if (!e.ok()) {
    return absl::StrCat("event: failure\ndata: ", JsonQuote(std::string(e.status().message())),
                        "\n\n");
  }
  if (e->json == *last) return ": unchanged\n\n";
  *last = e->json;
  return absl::StrCat("data: ", e->json, "\n\n");
}

void ServeEvents(httplib::Response& res, std::function<absl::StatusOr<StreamEvent>()> make,
                 std::function<bool()> wait) {
  struct State {
    std::string last;
    bool first = true;
  };
  auto st = std::make_shared<State>();
  res.set_header("X-Accel-Buffering", "no");  // a reverse proxy must not buffer the stream
  res.set_chunked_content_provider("text/event-stream",
                                   [st, make, wait](size_t, httplib::DataSink& sink) {
                                     if (!st->first && !wait()) {
                                       sink.done();
                                       return true;
                                     }
                                     st->first = false;
                                     const absl::StatusOr<StreamEvent> e = make();
                                     const std::string chunk = EventChunk(e, &st->last);
                                     if (!sink.write(chunk.data(), chunk.size()))
                                       return false;  // client gone
                                     if (!e.ok() || e->final) sink.done();
                                     return true;
                                   });
}

}  // namespace bpmcal::server::http
