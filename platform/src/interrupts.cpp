#include "juggler/platform/interrupts.hpp"

#include <csignal>

namespace juggler::platform {
namespace {

std::atomic<int> g_interrupts{0};
static_assert(std::atomic<int>::is_always_lock_free);  // safe in a signal handler
extern "C" void on_interrupt(int) { g_interrupts.fetch_add(1); }

}  // namespace

InterruptScope::InterruptScope() {
  g_interrupts.store(0);
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

int InterruptScope::count() noexcept { return g_interrupts.load(std::memory_order_relaxed); }

void InterruptScope::restore() noexcept {
  if (!installed_) return;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  installed_ = false;
}

}  // namespace juggler::platform
