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
/// The QoS of one reader or writer here; always volatile (a sample published before a reader
/// matched is not seen).
struct EndpointQos {
  bool reliable = false;             ///< best effort otherwise
  std::int64_t max_blocking_ns = 0;  ///< reliable only: how long a write may wait for room
  std::int32_t keep_last = 1;        ///< history depth
  bool dispose_unregistered = true;  ///< writer only: dispose an instance when it is unregistered
};
/// A writer (reader) of `e`'s topic with `qos`. Throws std::runtime_error naming the call and
/// `what` (the topic's role) on failure.
std::int32_t create_writer(const TopicEndpoint& e, const EndpointQos& qos, const char* what);
std::int32_t create_reader(const TopicEndpoint& e, const EndpointQos& qos, const char* what);
/// Registers the instance of `key` (a sample of the writer's type) with `writer`, so that its
/// writes skip the instance lookup; returns the dds_instance_handle_t. Throws like create_writer.
std::uint64_t register_instance(std::int32_t writer, const void* key, const char* what);
/// A waitset in `e`'s participant that wakes when `reader` holds a sample matching `mask` (a
/// read condition's sample, view and instance states). Throws std::runtime_error naming the call.
std::int32_t open_waitset(const TopicEndpoint& e, std::int32_t reader, std::uint32_t mask);
/// Deletes the participant (and everything in it) and releases the domain; idempotent.
void close_topic(std::uint32_t domain_id, TopicEndpoint& e) noexcept;

}  // namespace juggler::dds::detail
