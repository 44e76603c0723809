#pragma once
// Version and source revision of this build, recorded in every file grancorr writes.
namespace grancorr::formats {
const char* version() noexcept;          // e.g. "0.1.0"
const char* source_revision() noexcept;  // git revision at build time, "-dirty" if modified, or "unknown"
}  // namespace grancorr::formats
