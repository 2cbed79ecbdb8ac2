#include "juggler/core/alloc_guard.hpp"

#include <atomic>
#include <cstddef>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define JUGGLER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define JUGGLER_ASAN 1
#endif
#endif

namespace juggler::core::alloc {
namespace {
std::atomic<std::uint64_t> g_count{0};
std::atomic<bool> g_hooked{false};
thread_local int t_depth = 0;  // constant-initialised: safe to read from inside malloc
inline void note() noexcept {
  if (t_depth > 0) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

std::uint64_t count() noexcept { return g_count.load(std::memory_order_relaxed); }
bool hooked() noexcept { return g_hooked.load(std::memory_order_relaxed); }
Scope::Scope() noexcept { ++t_depth; }
Scope::~Scope() { --t_depth; }

bool self_test() noexcept {
  const std::uint64_t before = count();
  {
    Scope scope;
    // Through a volatile pointer: the optimiser may otherwise elide a malloc/free pair.
    void* (*volatile allocate)(std::size_t) = std::malloc;
    void* volatile p = allocate(64);
    std::free(p);
  }
  return count() == before + 1;
}

}  // namespace juggler::core::alloc

#if defined(JUGGLER_ASAN)
// Declared here: GCC 12 ships the runtime but not <sanitizer/allocator_interface.h>.
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) { juggler::core::alloc::note(); }
void on_free(const volatile void*) {}
const bool g_installed = [] {
  const bool ok = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
  juggler::core::alloc::g_hooked.store(ok);
  return ok;
}();
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t n) {
  juggler::core::alloc::note();
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  juggler::core::alloc::note();
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  juggler::core::alloc::note();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"
namespace {
const bool g_installed = [] {
  juggler::core::alloc::g_hooked.store(true);
  return true;
}();
}  // namespace
#endif
