#include "juggler/core/alloc_guard.hpp"

#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

// Under ASan or TSan the sanitizer owns malloc: count through its allocation hooks instead.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define JUGGLER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define JUGGLER_ASAN 1
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define JUGGLER_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define JUGGLER_TSAN 1
#endif
#endif

namespace juggler::core::alloc {
namespace {
std::atomic<std::uint64_t> g_count{0};
std::atomic<std::uint64_t> g_exempt{0};
std::atomic<bool> g_hooked{false};
thread_local int t_depth = 0;  // constant-initialised: safe to read from inside malloc
thread_local int t_exempt = 0;
inline void note() noexcept {
  if (t_depth <= 0) return;
  (t_exempt > 0 ? g_exempt : g_count).fetch_add(1, std::memory_order_relaxed);
}

// Each probe allocates once through one entry point and frees the block. The calls go through
// volatile function pointers or escape through a volatile sink, so the optimiser cannot elide
// them.
void* volatile g_sink = nullptr;
template <typename F>
F* opaque(F* f) noexcept {
  F* volatile p = f;
  return p;
}
void probe(Allocator a) noexcept {
  switch (a) {
    case Allocator::kMalloc:
      g_sink = opaque(&::malloc)(64);
      std::free(g_sink);
      break;
    case Allocator::kCalloc:
      g_sink = opaque(&::calloc)(4, 16);
      std::free(g_sink);
      break;
    case Allocator::kRealloc:
      g_sink = opaque(&::realloc)(nullptr, 64);
      std::free(g_sink);
      break;
    case Allocator::kMemalign:
      g_sink = opaque(&::memalign)(64, 64);
      std::free(g_sink);
      break;
    case Allocator::kAlignedAlloc:
      g_sink = opaque(&::aligned_alloc)(64, 64);
      std::free(g_sink);
      break;
    case Allocator::kPosixMemalign: {
      void* p = nullptr;
      if (opaque(&::posix_memalign)(&p, 64, 64) == 0) g_sink = p;
      std::free(p);
      break;
    }
    case Allocator::kValloc:
      g_sink = opaque(&::valloc)(64);
      std::free(g_sink);
      break;
    case Allocator::kPvalloc:
      g_sink = opaque(&::pvalloc)(64);
      std::free(g_sink);
      break;
    case Allocator::kNew:
      g_sink = ::operator new(64);
      ::operator delete(g_sink);
      break;
    case Allocator::kNewArray:
      g_sink = ::operator new[](64);
      ::operator delete[](g_sink);
      break;
    case Allocator::kNewNothrow:
      g_sink = ::operator new(64, std::nothrow);
      ::operator delete(g_sink);
      break;
    case Allocator::kNewAligned:
      g_sink = ::operator new (64, std::align_val_t{128});
      ::operator delete (g_sink, std::align_val_t{128});
      break;
    case Allocator::kNewArrayAligned:
      g_sink = ::operator new[](64, std::align_val_t{128});
      ::operator delete[](g_sink, std::align_val_t{128});
      break;
    case Allocator::kCount: break;
  }
}
}  // namespace

std::uint64_t count() noexcept { return g_count.load(std::memory_order_relaxed); }
std::uint64_t exempt_count() noexcept { return g_exempt.load(std::memory_order_relaxed); }
bool hooked() noexcept { return g_hooked.load(std::memory_order_relaxed); }
Scope::Scope() noexcept { ++t_depth; }
Scope::~Scope() { --t_depth; }
Exempt::Exempt() noexcept { ++t_exempt; }
Exempt::~Exempt() { --t_exempt; }

const char* to_string(Allocator a) noexcept {
  switch (a) {
    case Allocator::kMalloc: return "malloc";
    case Allocator::kCalloc: return "calloc";
    case Allocator::kRealloc: return "realloc";
    case Allocator::kMemalign: return "memalign";
    case Allocator::kAlignedAlloc: return "aligned_alloc";
    case Allocator::kPosixMemalign: return "posix_memalign";
    case Allocator::kValloc: return "valloc";
    case Allocator::kPvalloc: return "pvalloc";
    case Allocator::kNew: return "operator new";
    case Allocator::kNewArray: return "operator new[]";
    case Allocator::kNewNothrow: return "operator new(nothrow)";
    case Allocator::kNewAligned: return "operator new(align_val_t)";
    case Allocator::kNewArrayAligned: return "operator new[](align_val_t)";
    case Allocator::kCount: break;
  }
  return "?";
}

bool self_test(Allocator a) noexcept {
  const std::uint64_t before = count();
  {
    Scope scope;
    probe(a);
  }
  return count() == before + 1;
}

bool self_test() noexcept {
  for (std::size_t i = 0; i < kAllocators; ++i) {
    if (!self_test(static_cast<Allocator>(i))) return false;
  }
  const std::uint64_t before = count();
  const std::uint64_t exempt_before = exempt_count();
  {
    Scope scope;
    Exempt exempt;
    probe(Allocator::kMalloc);
  }
  return count() == before && exempt_count() == exempt_before + 1;
}

}  // namespace juggler::core::alloc

#if defined(JUGGLER_ASAN)
// Declared here: GCC 12 ships the runtime but not <sanitizer/allocator_interface.h>.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) { juggler::core::alloc::note(); }
void on_free(const volatile void*) {}
const bool g_installed = [] {
  const bool ok = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
  juggler::core::alloc::g_hooked.store(ok);
  return ok;
}();
}  // namespace
#if defined(JUGGLER_TSAN)
// TSan's aligned allocators (GCC 12's libtsan and clang 14's runtime alike) do not run the malloc
// hooks, so the self-test saw none of them: count them here and forward to TSan's interceptors,
// which the runtime exports under these names (the plain names are weak aliases we override).
extern "C" {
void* __interceptor_memalign(std::size_t, std::size_t);
void* __interceptor_aligned_alloc(std::size_t, std::size_t);
int __interceptor_posix_memalign(void**, std::size_t, std::size_t);
void* __interceptor_valloc(std::size_t);
void* __interceptor_pvalloc(std::size_t);

void* memalign(std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  return __interceptor_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  return __interceptor_aligned_alloc(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  return __interceptor_posix_memalign(out, a, n);
}
void* valloc(std::size_t n) {
  juggler::core::alloc::note();
  return __interceptor_valloc(n);
}
void* pvalloc(std::size_t n) {
  juggler::core::alloc::note();
  return __interceptor_pvalloc(n);
}
}  // extern "C"
#endif
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);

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
  if (a == 0 || (a & (a - 1)) != 0) {  // as glibc: a power of two, else EINVAL
    errno = EINVAL;
    return nullptr;
  }
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  juggler::core::alloc::note();
  // POSIX: a power of two and a multiple of sizeof(void*), else EINVAL; *out is left alone on
  // failure.
  if (a < sizeof(void*) || (a & (a - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(a, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  juggler::core::alloc::note();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  juggler::core::alloc::note();
  return __libc_pvalloc(n);
}
}  // extern "C"
namespace {
const bool g_installed = [] {
  juggler::core::alloc::g_hooked.store(true);
  return true;
}();
}  // namespace
#endif
