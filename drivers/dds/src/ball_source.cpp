#include "juggler/dds/ball_source.hpp"

#include <dds/dds.h>

#include <ctime>
#include <stdexcept>

#include "domain.hpp"
#include "juggler/dds/wire/ball.h"

namespace juggler::dds {

namespace {
// Read, not take: a taken sample's buffer goes back to Cyclone's serdata pool from the taking
// thread, and the first time that thread's share of the pool fills (after 256 samples) Cyclone
// mallocs a 2056-byte magazine inside dds_take -- in the control loop. Samples only read stay in
// the reader's keep-last history, and Cyclone frees them in its receive thread when newer ones
// push them out; the loop reads each sample once (NOT_READ) and never frees one.
constexpr std::uint32_t kUnreadMask =
    DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE;
}  // namespace

struct DdsBallSource::Buffers {
  juggler_dds_wire_BallObservation samples[kTakeBatch];
  void* ptrs[kTakeBatch];
  dds_sample_info_t infos[kTakeBatch];
};

DdsBallSource::DdsBallSource(const DdsParams& params, const hal::Clock& clock)
    : params_(params), clock_(clock), filter_(params.check) {}

DdsBallSource::~DdsBallSource() { teardown(); }

void DdsBallSource::configure() {
  teardown();
  if (params_.reader_depth == 0) throw std::runtime_error("dds: reader_depth must be at least 1");
  buffers_ = new Buffers{};
  for (std::size_t i = 0; i < kTakeBatch; ++i) buffers_->ptrs[i] = &buffers_->samples[i];
  filter_ = SampleFilter(params_.check);
  try {
    detail::open_topic(params_, &juggler_dds_wire_BallObservation_desc, params_.ball_topic, "ball",
                       endpoint_);
    reader_ = detail::create_reader(
        endpoint_, {.keep_last = static_cast<std::int32_t>(params_.reader_depth)}, "ball");
    waitset_ = detail::open_waitset(endpoint_, reader_, kUnreadMask);
  } catch (...) {
    teardown();
    throw;
  }
}

void DdsBallSource::deactivate() { teardown(); }

void DdsBallSource::teardown() noexcept {
  detail::close_topic(params_.domain_id, endpoint_);
  reader_ = waitset_ = 0;
  delete buffers_;
  buffers_ = nullptr;
}

bool DdsBallSource::wait(Nanos timeout_ns) noexcept {
  if (waitset_ <= 0) return false;
  return dds_waitset_wait(waitset_, nullptr, 0, timeout_ns) > 0;
}

std::uint32_t DdsBallSource::matched_writers() const noexcept {
  dds_subscription_matched_status_t st{};
  if (reader_ <= 0 || dds_get_subscription_matched_status(reader_, &st) < 0) return 0;
  return st.current_count;
}

int DdsBallSource::poll(std::span<hal::BallObservation> out) noexcept {
  if (reader_ <= 0 || buffers_ == nullptr) return -1;
  int written = 0;
  // Take at most what fits: the rest stays in the reader's history for the next poll (up to its
  // depth; beyond that keep-last drops the oldest, which is what a tracker stream wants).
  while (static_cast<std::size_t>(written) < out.size()) {
    const std::size_t room = out.size() - static_cast<std::size_t>(written);
    const std::size_t want = room < kTakeBatch ? room : kTakeBatch;
    const dds_return_t n = dds_read_mask(reader_, buffers_->ptrs, buffers_->infos, want,
                                         static_cast<uint32_t>(want), kUnreadMask);
    if (n < 0) return -1;
    if (n == 0) break;
    const Nanos receive_ns = clock_.now();
    for (dds_return_t i = 0; i < n; ++i) {
      const dds_sample_info_t& info = buffers_->infos[i];
      if (!info.valid_data) {
        filter_.note_invalid();
        continue;
      }
      const juggler_dds_wire_BallObservation& w = buffers_->samples[i];
      const RawBallSample raw{w.tracker_id,
                              w.capture_ns,
                              w.seq,
                              {w.position_m[0], w.position_m[1], w.position_m[2]},
                              w.sigma_m};
      hal::BallObservation obs{};
      if (accepted(filter_.process(raw, receive_ns, obs))) {
        // Oldest first across trackers: insert by capture time (the batch is small).
        int k = written++;
        while (k > 0 &&
               out[static_cast<std::size_t>(k - 1)].capture_stamp_ns > obs.capture_stamp_ns) {
          out[static_cast<std::size_t>(k)] = out[static_cast<std::size_t>(k - 1)];
          --k;
        }
        out[static_cast<std::size_t>(k)] = obs;
      }
    }
    if (static_cast<std::size_t>(n) < want) break;
  }
  return written;
}

}  // namespace juggler::dds
