#pragma once
// What Cyclone reports of a domain this process opened: the network interfaces it bound.
// Start-up and diagnostics only (main thread); allocates.
#include <cstdint>
#include <string>
#include <string_view>

namespace juggler::dds {

/// Cyclone's own list of the interfaces the domain `domain_id` of this process bound, as its
/// trace says it when the domain is created (Cyclone 0.10: "lo (index 1 priority 2)"); empty if
/// the domain is not open.
[[nodiscard]] std::string selected_interfaces(std::uint32_t domain_id);

/// A participant holding its domain, and one topic in it: what each reader and writer here
/// starts from (opened and closed by the driver's own helpers).
struct TopicEndpoint {
  std::int32_t participant = 0;  ///< dds_entity_t; 0: not open
  std::int32_t topic = 0;
  bool domain_held = false;
};

/// True if Cyclone's `selected` list (the text after "selected interfaces: ") names `name`.
[[nodiscard]] bool names_interface(std::string_view selected, std::string_view name) noexcept;

}  // namespace juggler::dds
