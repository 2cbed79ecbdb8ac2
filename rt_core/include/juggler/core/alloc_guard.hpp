#pragma once
// Counts heap allocations made while a `Scope` is open on the calling thread — the proof that the
// control loop allocates nothing after activation (after Drake's test utilities' malloc guard).
//
// The counter interposes malloc & co. in any program that links this object (it forwards to
// glibc's __libc_* functions); under AddressSanitizer it uses the sanitizer's allocation hooks
// instead. `hooked()` says whether counting works in this program, so a test can prove it is not
// vacuous, and `self_test()` calls every interposed allocator once under a scope and checks that
// each call was seen.
//
// A backend that allocates by design inside the loop (the Simbody plant) opens an `Exempt` scope
// around that work: its allocations are counted apart (`exempt_count()`), so `count()` means
// exactly the core and the drivers.
#include <cstddef>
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

/// Allocations counted so far while an `Exempt` scope was open (over all threads).
[[nodiscard]] std::uint64_t exempt_count() noexcept;

/// Inside a Scope: allocations on this thread go to `exempt_count()` instead of `count()`.
class Exempt {
 public:
  Exempt() noexcept;
  ~Exempt();
  Exempt(const Exempt&) = delete;
  Exempt& operator=(const Exempt&) = delete;
};

/// The allocators the guard must see, one self-test probe each.
enum class Allocator : std::uint8_t {
  kMalloc,
  kCalloc,
  kRealloc,
  kMemalign,
  kAlignedAlloc,
  kPosixMemalign,
  kValloc,
  kPvalloc,
  kNew,
  kNewArray,
  kNewNothrow,
  kNewAligned,
  kNewArrayAligned,
  kCount,
};
inline constexpr std::size_t kAllocators = static_cast<std::size_t>(Allocator::kCount);
[[nodiscard]] const char* to_string(Allocator a) noexcept;

/// Calls `a` once inside a Scope (and frees the block); true if the counter saw exactly one
/// allocation.
[[nodiscard]] bool self_test(Allocator a) noexcept;

/// True if every allocator passes `self_test(a)` and an Exempt scope diverts its allocation.
[[nodiscard]] bool self_test() noexcept;

}  // namespace juggler::core::alloc
