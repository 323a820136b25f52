// The dashboard's pages, scripts and styles (server/http/assets/), embedded in the binary at
// build time by embed_assets.cmake, so the coordinator serves every asset itself (offline-first:
// no CDN, no files to install). Immutable; thread-safe.
#pragma once

#include <span>
#include <string_view>

namespace bpmcal::server::http {

struct Asset {
  std::string_view name;          // file name, e.g. "app.js"
  std::string_view content_type;  // e.g. "text/javascript; charset=utf-8"
  std::string_view body;
};

std::span<const Asset> EmbeddedAssets();

// The asset called `name`, or nullptr.
const Asset* FindAsset(std::string_view name);

}  // namespace bpmcal::server::http
