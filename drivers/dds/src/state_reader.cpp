#include "juggler/dds/state_reader.hpp"

#include <dds/dds.h>

#include <algorithm>

#include "domain.hpp"

namespace juggler::dds {

namespace {
constexpr std::size_t kTakeBatch = 64;
}  // namespace

DdsStateReader::DdsStateReader(const DdsParams& params) : params_(params) {}
DdsStateReader::~DdsStateReader() { shutdown(); }

void DdsStateReader::configure() {
  shutdown();
  try {
    detail::open_topic(params_, &juggler_dds_wire_JugglerState_desc, params_.state_topic, "state",
                       endpoint_);
    reader_ = detail::create_reader(
        endpoint_, {.reliable = true, .max_blocking_ns = DDS_MSECS(100), .keep_last = 256},
        "state");
    waitset_ = detail::open_waitset(endpoint_, reader_, DDS_ANY_STATE);
  } catch (...) {
    shutdown();
    throw;
  }
}

void DdsStateReader::shutdown() noexcept {
  detail::close_topic(params_.domain_id, endpoint_);
  reader_ = waitset_ = 0;
}

bool DdsStateReader::wait(std::int64_t timeout_ns) noexcept {
  if (waitset_ <= 0) return false;
  return dds_waitset_wait(waitset_, nullptr, 0, timeout_ns) > 0;
}

int DdsStateReader::take(std::span<StateSample> out) noexcept {
  if (reader_ <= 0) return -1;
  void* ptrs[kTakeBatch];
  dds_sample_info_t infos[kTakeBatch];
  StateSample batch[kTakeBatch];
  std::size_t written = 0;
  while (written < out.size()) {
    const std::size_t want = std::min(kTakeBatch, out.size() - written);
    for (std::size_t i = 0; i < want; ++i) ptrs[i] = &batch[i];
    const dds_return_t n = dds_take(reader_, ptrs, infos, want, static_cast<std::uint32_t>(want));
    if (n < 0) return -1;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) out[written++] = batch[i];
    }
    if (static_cast<std::size_t>(n) < want) break;
  }
  return static_cast<int>(written);
}

std::uint32_t DdsStateReader::matched_writers() const noexcept {
  dds_subscription_matched_status_t st{};
  if (reader_ <= 0 || dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
  return st.current_count;
}

}  // namespace juggler::dds
