#include "telemetry.hpp"

#include <algorithm>
#include <chrono>
#include <exception>

namespace juggler::app {

TelemetryPipeline::TelemetryPipeline(const hal::GroundTruthView* truth, TelemetryMode mode)
    : ring_(std::make_unique<Ring>()), truth_(truth), mode_(mode) {}

TelemetryPipeline::~TelemetryPipeline() { stop(); }

void TelemetryPipeline::add(hal::TelemetryConsumer& consumer) {
  consumers_.push_back(&consumer);
  failed_.push_back(false);
}

void TelemetryPipeline::start() {
  if (!drainer_.joinable()) drainer_ = std::thread([this] { drain(); });
}

void TelemetryPipeline::stop() {
  if (!drainer_.joinable()) return;
  stop_.store(true);
  drainer_.join();
}

void TelemetryPipeline::record(const hal::CycleRecord& cycle) noexcept {
  hal::TelemetryRow row;
  row.cycle = cycle;
  row.has_truth = truth_ != nullptr;
  if (first_row_) {
    first_row_ = false;
    run_start_ = std::min(run_start_, cycle.stamp_ns);
  }
  row.run_start_ns = run_start_;
  if (truth_ != nullptr) {
    truth_->read(row.truth);
  } else {
    row.truth = {};
  }
  recorded_.fetch_add(1, std::memory_order_relaxed);
  if (mode_ == TelemetryMode::kLossless) {
    while (ring_->full()) std::this_thread::yield();
  }
  (void)ring_->push(row);  // drop when full: counted by the ring
}

std::string TelemetryPipeline::consumer_error() const {
  const std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

void TelemetryPipeline::deliver(const hal::TelemetryRow& row) {
  for (std::size_t i = 0; i < consumers_.size(); ++i) {
    if (failed_[i]) continue;
    try {
      consumers_[i]->consume(row);
    } catch (const std::exception& e) {
      failed_[i] = true;
      const std::lock_guard<std::mutex> lock(error_mutex_);
      if (error_.empty()) error_ = e.what();
    }
  }
  delivered_.fetch_add(1, std::memory_order_relaxed);
}

void TelemetryPipeline::drain() {
  hal::TelemetryRow row;
  for (;;) {
    const bool stopping = stop_.load();
    bool any = false;
    while (ring_->pop(row)) {
      any = true;
      deliver(row);
    }
    if (stopping && !any) break;
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (std::size_t i = 0; i < consumers_.size(); ++i) {
    if (failed_[i]) continue;
    try {
      consumers_[i]->finish();
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(error_mutex_);
      if (error_.empty()) error_ = e.what();
    }
  }
}

}  // namespace juggler::app
