#pragma once
// SIGINT and SIGTERM, as both programs' loops take them: counted, never acted on in the handler.
#include <atomic>

namespace juggler::platform {

/// While alive, SIGINT and SIGTERM are counted (from zero) instead of ending the process; the loop
/// reads `count()` at its cycle boundary. Restores the default actions when destroyed or by
/// `restore()`. One at a time per process.
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope() { restore(); }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  /// Signals received since the scope began (still readable after restore()).
  [[nodiscard]] static int count() noexcept;
  /// Back to the default actions (idempotent).
  void restore() noexcept;

 private:
  bool installed_ = true;
};

}  // namespace juggler::platform
