// Server-Sent Events (text/event-stream) over cpp-httplib for the dashboard's live pages: the
// endpoint's JSON as one `data:` line, sent again whenever it changes, a comment line when it
// did not (which also notices a client that went away), and the end of the stream after a
// final state. Each open stream holds one thread of the server's pool.
#pragma once

#include <functional>
#include <string>

#include "absl/status/statusor.h"

namespace httplib {
struct Response;
}

namespace bpmcal::server::http {

struct StreamEvent {
  std::string json;    // one line (JsonWriter never writes a newline)
  bool final = false;  // nothing will change any more: the stream ends after it
};

// The bytes to send for `e` when `*last` was the JSON sent before (updated): "data: JSON\n\n"
// for new JSON, ": unchanged\n\n" for the same, "event: failure\ndata: \"message\"\n\n" for an
// error. Pure.
std::string EventChunk(const absl::StatusOr<StreamEvent>& e, std::string* last);

// Makes `res` a stream: `make` gives each event; before every event but the first, `wait`
// blocks until something may have changed and returns false to end the stream (shutdown). The
// stream also ends after an error or a final event. `make` and `wait` run on the server's
// thread and must stay valid while the stream is open (capture by value).
void ServeEvents(httplib::Response& res, std::function<absl::StatusOr<StreamEvent>()> make,
                 std::function<bool()> wait);

}  // namespace bpmcal::server::http
