#pragma once
// One Cyclone domain per domain id per process, shared by every reader and writer in it
// (dds_create_domain refuses a second creation of the same id). Start-up and shutdown only.
#include <cstdint>
#include <string>

#include "juggler/dds/domain.hpp"
#include "juggler/dds/params.hpp"

struct dds_topic_descriptor;  // Cyclone's dds_topic_descriptor_t

namespace juggler::dds::detail {

/// Opens the domain `params.domain_id` on first use, counts users after that. On first use:
/// the Cyclone XML with the interface put in (load_cyclone_config), a check that the interface
/// exists here, the domain created, and Cyclone's own report of the interfaces it selected
/// checked to name it. A later user must bring the same XML and interface (it would otherwise
/// silently get the first one's). Throws std::runtime_error, one line, on any failure.
void acquire_domain(const DdsParams& params);
/// Drops one use; the last one deletes the domain and everything in it.
void release_domain(std::uint32_t domain_id) noexcept;

/// "what failed: dds_strretcode(rc)" as an exception, when rc < 0. Returns rc otherwise.
std::int32_t check(std::int32_t rc, const char* what);

/// Acquires `params.domain_id`, creates a participant and the topic `name` of `type` into `out`.
/// Throws std::runtime_error naming the call (`what` names the topic's role: "state"); `out` may
/// then hold a part, which close_topic undoes.
void open_topic(const DdsParams& params, const dds_topic_descriptor* type, const std::string& name,
                const char* what, TopicEndpoint& out);
/// Deletes the participant (and everything in it) and releases the domain; idempotent.
void close_topic(std::uint32_t domain_id, TopicEndpoint& e) noexcept;

}  // namespace juggler::dds::detail
