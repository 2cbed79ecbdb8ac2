#include "domain.hpp"

#include <dds/dds.h>

#include <map>
#include <mutex>
#include <stdexcept>

namespace juggler::dds::detail {
namespace {
struct Entry {
  dds_entity_t handle = 0;
  int users = 0;
};
std::mutex g_mutex;
std::map<std::uint32_t, Entry>& domains() {
  static std::map<std::uint32_t, Entry> m;
  return m;
}
}  // namespace

std::int32_t check(std::int32_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string("dds: ") + what + ": " + dds_strretcode(rc));
  return rc;
}

void acquire_domain(std::uint32_t domain_id, const std::string& xml) {
  const std::lock_guard lock(g_mutex);
  Entry& e = domains()[domain_id];
  if (e.users == 0) {
    const dds_entity_t h = dds_create_domain(domain_id, xml.empty() ? nullptr : xml.c_str());
    if (h < 0) {
      domains().erase(domain_id);
      check(h, "dds_create_domain (is the Cyclone XML valid?)");
    }
    e.handle = h;
  }
  ++e.users;
}

void release_domain(std::uint32_t domain_id) noexcept {
  const std::lock_guard lock(g_mutex);
  auto it = domains().find(domain_id);
  if (it == domains().end()) return;
  if (--it->second.users == 0) {
    dds_delete(it->second.handle);
    domains().erase(it);
  }
}

}  // namespace juggler::dds::detail
