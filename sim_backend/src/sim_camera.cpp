#include "juggler/sim/sim_camera.hpp"

#include <cmath>
#include <stdexcept>

namespace juggler::sim {

SimCamera::SimCamera(const CameraParams& params, std::uint64_t seed, const hal::Clock& clock)
    : params_(params), clock_(clock), rng_(seed), latency_ns_(hal::to_nanos(params.latency_s)) {
  if (!(params.rate_hz > 0.0) || !(params.latency_s >= 0.0) || !(params.noise_m >= 0.0) ||
      !(params.dropout_probability >= 0.0 && params.dropout_probability <= 1.0)) {
    throw std::invalid_argument(
        "sim::SimCamera: needs rate_hz > 0, latency_s >= 0, noise_m >= 0, dropout in [0, 1]");
  }
}

double SimCamera::uniform() noexcept { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double SimCamera::gaussian() noexcept {
  // Box-Muller written out (not std::normal_distribution) so the stream is the same with every
  // standard library.
  constexpr double kTwoPi = 6.283185307179586476925;
  const double u1 = 1.0 - uniform();  // (0, 1]
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

void SimCamera::on_step(hal::Nanos t_ns, const Eigen::Vector3d& ball_position_m) noexcept {
  auto nominal_ns = [this](std::uint64_t k) {
    return hal::to_nanos(static_cast<double>(k) / params_.rate_hz);
  };
  if (t_ns < nominal_ns(next_capture_index_)) return;
  while (nominal_ns(next_capture_index_) <= t_ns) ++next_capture_index_;

  ++stats_.captures;
  ++seq_;
  // Draw the same numbers whether or not the sample is dropped, so a change of the dropout
  // rate does not reshuffle the noise.
  const bool drop = uniform() < params_.dropout_probability;
  Eigen::Vector3d noise(gaussian(), gaussian(), gaussian());
  if (drop) {
    ++stats_.dropped;
    return;
  }
  if (count_ == kCapacity) {  // nobody is polling: lose the oldest
    head_ = (head_ + 1) % kCapacity;
    --count_;
    ++stats_.overflowed;
  }
  InFlight& slot = ring_[(head_ + count_) % kCapacity];
  slot.deliver_ns = t_ns + latency_ns_;
  slot.obs.capture_stamp_ns = t_ns;
  slot.obs.seq = seq_;
  slot.obs.position_m.map() = ball_position_m + params_.noise_m * noise;
  slot.obs.sigma_m = static_cast<float>(params_.noise_m);
  ++count_;
}

int SimCamera::poll(std::span<hal::BallObservation> out) noexcept {
  const hal::Nanos now = clock_.now();
  std::size_t n = 0;
  while (n < out.size() && count_ > 0 && ring_[head_].deliver_ns <= now) {
    out[n++] = ring_[head_].obs;
    head_ = (head_ + 1) % kCapacity;
    --count_;
  }
  stats_.delivered += n;
  return static_cast<int>(n);
}

}  // namespace juggler::sim
