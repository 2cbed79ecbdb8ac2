#pragma once
// Counts heap allocations made while a `Scope` is open on the calling thread — the proof that the
// control loop allocates nothing after activation (after Drake's test utilities' malloc guard).
//
// The counter interposes malloc & co. in any program that links this object (it forwards to
// glibc's __libc_* functions); under AddressSanitizer it uses the sanitizer's allocation hooks
// instead. `hooked()` says whether counting works in this program, so a test can prove it is not
// vacuous (and `self_test()` makes one allocation under a scope and checks it was seen).
#include <cstdint>

namespace juggler::core::alloc {

/// Allocations counted so far, over all threads, while their thread had a Scope open.
[[nodiscard]] std::uint64_t count() noexcept;

/// True when the allocation hook is installed in this program.
[[nodiscard]] bool hooked() noexcept;

/// Opens a counting scope on this thread. Scopes nest.
class Scope {
 public:
  Scope() noexcept;
  ~Scope();
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;
};

/// Allocates and frees one block inside a Scope; true if the counter saw it.
[[nodiscard]] bool self_test() noexcept;

}  // namespace juggler::core::alloc
