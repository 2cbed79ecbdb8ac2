#include "domain.hpp"

#include <dds/dds.h>

#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "juggler/dds/domain.hpp"

namespace juggler::dds {
namespace detail {
namespace {

struct Entry {
  dds_entity_t handle = 0;
  int users = 0;
  std::string xml;       ///< what it was created from (the interface put in)
  std::string selected;  ///< Cyclone's "selected interfaces" list
};
std::mutex g_mutex;
std::map<std::uint32_t, Entry>& domains() {
  static std::map<std::uint32_t, Entry> m;
  return m;
}

// Cyclone reports the interfaces it selected in its trace, category "config", while the domain
// is created; nothing in its API says it. So the domain is created with that category on (ahead
// of the file's own XML, which may override the output file) and with a trace sink that keeps
// the one line. Its log (errors, warnings) is held meanwhile too: a failure then becomes one
// line naming Cyclone's reason, and on success the lines are written to stderr as Cyclone would
// have. The sinks are global to Cyclone, hence set only around the creation, under g_mutex;
// their state is static so a late call finds it alive.
constexpr std::string_view kSelected = "selected interfaces: ";
constexpr const char* kTraceConfig =
    "<CycloneDDS><Domain Id=\"any\"><Tracing><Category>config</Category>"
    "<OutputFile>/dev/null</OutputFile></Tracing></Domain></CycloneDDS>";
std::mutex g_sink_mutex;
std::string g_selected;                                  // guarded by g_sink_mutex
std::vector<std::pair<std::string, std::string>> g_log;  // (whole line, text); g_sink_mutex

std::string_view without_newline(std::string_view s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

void trace_sink(void*, const dds_log_data_t* data) {
  const std::string_view message(data->message, data->size);
  const auto at = message.find(kSelected);
  if (at == std::string_view::npos) return;
  const std::lock_guard lock(g_sink_mutex);
  g_selected.assign(without_newline(message.substr(at + kSelected.size())));
}

void log_sink(void*, const dds_log_data_t* data) {
  // `message` is the text alone; Cyclone's header (time, domain, thread) precedes it.
  const std::string_view text = without_newline(std::string_view(data->message, data->size));
  const std::string_view line(data->message - data->hdrsize, data->hdrsize + text.size());
  const std::lock_guard lock(g_sink_mutex);
  g_log.emplace_back(std::string(line) + "\n", std::string(text));
}

struct Created {
  dds_entity_t handle;
  std::string selected;  ///< Cyclone's "selected interfaces" list ("" if its trace did not say)
  std::string log;       ///< what Cyclone logged meanwhile, one line, "; " between messages
};

Created create_domain(std::uint32_t domain_id, const std::string& xml) {
  {
    const std::lock_guard lock(g_sink_mutex);
    g_selected.clear();
    g_log.clear();
  }
  const std::string config = std::string(kTraceConfig) + xml;
  dds_set_log_sink(log_sink, nullptr);
  dds_set_trace_sink(trace_sink, nullptr);
  const dds_entity_t h = dds_create_domain(domain_id, config.c_str());
  dds_set_trace_sink(nullptr, nullptr);
  dds_set_log_sink(nullptr, nullptr);
  const std::lock_guard lock(g_sink_mutex);
  Created c{h, g_selected, {}};
  for (const auto& [line, text] : g_log) {
    if (h >= 0) std::fwrite(line.data(), 1, line.size(), stderr);  // as Cyclone would have
    c.log += (c.log.empty() ? "" : "; ") + text;
  }
  g_log.clear();
  return c;
}

}  // namespace

std::int32_t check(std::int32_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string("dds: ") + what + ": " + dds_strretcode(rc));
  return rc;
}

void acquire_domain(const DdsParams& params) {
  const std::string xml = load_cyclone_config(params);
  const std::lock_guard lock(g_mutex);
  auto it = domains().find(params.domain_id);
  if (it != domains().end()) {
    if (it->second.xml != xml) {
      throw std::runtime_error("dds: domain " + std::to_string(params.domain_id) +
                               " is already open in this process with another Cyclone config "
                               "or interface than " +
                               params.config_path + " on " + params.network_interface);
    }
    ++it->second.users;
    return;
  }
  check_interface_exists(params.network_interface);
  const Created created = create_domain(params.domain_id, xml);
  const dds_entity_t h = created.handle;
  const std::string& selected = created.selected;
  if (h < 0) {
    throw std::runtime_error("dds: Cyclone could not open domain " +
                             std::to_string(params.domain_id) + " from " + params.config_path +
                             " on " + params.network_interface + ": " +
                             (created.log.empty() ? std::string(dds_strretcode(h)) : created.log));
  }
  if (!names_interface(selected, params.network_interface)) {
    dds_delete(h);
    throw std::runtime_error(
        selected.empty()
            ? "dds: cannot verify that Cyclone bound " + params.network_interface +
                  ": its trace did not say which interfaces it selected (does the <Tracing> of " +
                  params.config_path + " leave out the config category?)"
            : "dds: Cyclone bound " + selected + ", not the configured interface " +
                  params.network_interface + " (" + params.config_path + ")");
  }
  domains()[params.domain_id] = Entry{h, 1, xml, selected};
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

void open_topic(const DdsParams& params, const dds_topic_descriptor* type, const std::string& name,
                const char* what, TopicEndpoint& out) {
  acquire_domain(params);
  out.domain_held = true;
  out.participant =
      check(dds_create_participant(params.domain_id, nullptr, nullptr), "dds_create_participant");
  const std::string call = std::string("dds_create_topic (") + what + ")";
  out.topic =
      check(dds_create_topic(out.participant, type, name.c_str(), nullptr, nullptr), call.c_str());
}

namespace {

dds_qos_t* make_qos(const EndpointQos& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       q.reliable ? q.max_blocking_ns : 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.keep_last);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  return qos;
}

}  // namespace

std::int32_t create_writer(const TopicEndpoint& e, const EndpointQos& q, const char* what) {
  dds_qos_t* qos = make_qos(q);
  if (!q.dispose_unregistered) dds_qset_writer_data_lifecycle(qos, false);
  const dds_entity_t writer = dds_create_writer(e.participant, e.topic, qos, nullptr);
  dds_delete_qos(qos);
  return check(writer, (std::string("dds_create_writer (") + what + ")").c_str());
}

std::int32_t create_reader(const TopicEndpoint& e, const EndpointQos& q, const char* what) {
  dds_qos_t* qos = make_qos(q);
  const dds_entity_t reader = dds_create_reader(e.participant, e.topic, qos, nullptr);
  dds_delete_qos(qos);
  return check(reader, (std::string("dds_create_reader (") + what + ")").c_str());
}

std::uint64_t register_instance(std::int32_t writer, const void* key, const char* what) {
  dds_instance_handle_t ih = 0;
  check(dds_register_instance(writer, &ih, key),
        (std::string("dds_register_instance (") + what + ")").c_str());
  return ih;
}

std::int32_t open_waitset(const TopicEndpoint& e, std::int32_t reader, std::uint32_t mask) {
  const dds_entity_t waitset = check(dds_create_waitset(e.participant), "dds_create_waitset");
  const dds_entity_t cond =
      check(dds_create_readcondition(reader, mask), "dds_create_readcondition");
  check(dds_waitset_attach(waitset, cond, 0), "dds_waitset_attach");
  return waitset;
}

void close_topic(std::uint32_t domain_id, TopicEndpoint& e) noexcept {
  if (e.participant > 0) dds_delete(e.participant);
  if (e.domain_held) release_domain(domain_id);
  e = TopicEndpoint{};
}

}  // namespace detail

std::string selected_interfaces(std::uint32_t domain_id) {
  const std::lock_guard lock(detail::g_mutex);
  const auto it = detail::domains().find(domain_id);
  return it == detail::domains().end() ? std::string() : it->second.selected;
}

bool names_interface(std::string_view selected, std::string_view name) noexcept {
  // "lo (index 1 priority 2), eth0 (index 2 priority 0)": each entry is NAME, a space, "(".
  std::string_view::size_type at = 0;
  while (at < selected.size()) {
    while (at < selected.size() && (selected[at] == ' ' || selected[at] == ',')) ++at;
    const auto end = selected.find(" (", at);
    if (end == std::string_view::npos) return selected.substr(at) == name;
    if (selected.substr(at, end - at) == name) return true;
    const auto close = selected.find(')', end);
    if (close == std::string_view::npos) return false;
    at = close + 1;
  }
  return false;
}

}  // namespace juggler::dds
