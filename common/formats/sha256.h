// SHA-256 of a byte string (OpenSSL's EVP), for content hashes of files the formats define
// (bed files, docs/scene-format.md "Bed files").
#pragma once

#include <string>
#include <string_view>

namespace bpmcal {

// The 32 raw digest bytes. Thread-safe.
std::string Sha256Raw(std::string_view bytes);

// Lower-case hex of Sha256Raw (64 characters). Thread-safe.
std::string Sha256Hex(std::string_view bytes);

// Lower-case hex of 32 raw bytes (or of any string). Pure.
std::string HexOf(std::string_view raw);

}  // namespace bpmcal
