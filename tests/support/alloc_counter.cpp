#include "support/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<std::size_t> g_count{0};
std::atomic<int> g_depth{0};
inline void note() {
  if (g_depth.load(std::memory_order_relaxed) > 0) g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PROPRIO_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(PROPRIO_ASAN)
// Under AddressSanitizer the allocator is the sanitizer's: count through its allocation hook
// instead of replacing malloc and operator new (which would bypass it).
#include <sanitizer/allocator_interface.h>
namespace {
void onAllocate(const volatile void*, std::size_t) { note(); }
void onFree(const volatile void*) {}
[[maybe_unused]] const int g_hooked = __sanitizer_install_malloc_and_free_hooks(onAllocate, onFree);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

#endif  // __SANITIZE_ADDRESS__

namespace proprio::test {
std::size_t allocationCount() { return g_count.load(); }
CountAllocations::CountAllocations() : start_(g_count.load()) { g_depth.fetch_add(1); }
CountAllocations::~CountAllocations() { g_depth.fetch_sub(1); }
std::size_t CountAllocations::count() const { return g_count.load() - start_; }
bool counterSeesAllocations() {
  CountAllocations probe;
  static void* (*volatile allocate)(std::size_t) = std::malloc;  // not optimised away
  std::free(allocate(16));
  return probe.count() >= 1;
}
}  // namespace proprio::test
