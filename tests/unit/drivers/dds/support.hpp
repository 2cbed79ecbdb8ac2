#pragma once
// Shared by the DDS driver tests: parameters on loopback with the shipped XML, a topic name of
// this process alone (tests in other processes may run on the same domain at the same time).
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "juggler/dds/params.hpp"

namespace juggler::dds::testing {

inline std::string unique_topic(const std::string& what) {
  static int counter = 0;
  return "juggler/test/" + what + "/" + std::to_string(::getpid()) + "/" +
         std::to_string(++counter);
}

inline DdsParams loopback_params(const std::string& what) {
  DdsParams p;
  p.config_path = std::string(JUGGLER_SOURCE_DIR) + "/cfg/dds/loopback.xml";
  p.network_interface = "lo";
  p.ball_topic = unique_topic(what + "_ball");
  p.state_topic = unique_topic(what + "_state");
  return p;
}

/// Polls `cond` every millisecond until it holds or `timeout_s` passes.
template <typename F>
bool eventually(F cond, double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return cond();
}

}  // namespace juggler::dds::testing
