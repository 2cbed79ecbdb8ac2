#pragma once
// One Cyclone domain per domain id per process, shared by every reader and writer in it
// (dds_create_domain refuses a second creation of the same id). Start-up and shutdown only.
#include <cstdint>
#include <string>

namespace juggler::dds::detail {

/// Creates the domain from the XML text on first use, counts users after that. A later user's
/// XML is ignored (the first one configured the domain). Throws std::runtime_error on failure.
void acquire_domain(std::uint32_t domain_id, const std::string& xml);
/// Drops one use; the last one deletes the domain and everything in it.
void release_domain(std::uint32_t domain_id) noexcept;

/// "what failed: dds_strretcode(rc)" as an exception, when rc < 0. Returns rc otherwise.
std::int32_t check(std::int32_t rc, const char* what);

}  // namespace juggler::dds::detail
