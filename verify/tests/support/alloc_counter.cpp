// The counter of alloc_counter.hpp (see there for why it sits at the malloc level).
#include "alloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>

namespace {
std::atomic<std::uint64_t> g_allocations{0};
inline void bump() noexcept { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

namespace thetad::test {
std::uint64_t malloc_count() noexcept { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace thetad::test

#if defined(__SANITIZE_ADDRESS__)
// Declared here rather than via <sanitizer/allocator_interface.h>, which Debian's GCC 12
// does not ship; the ASan runtime exports this hook installer (compiler-rt interface).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void on_malloc(const volatile void*, std::size_t) { bump(); }
void on_free(const volatile void*) {}
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) noexcept {
  bump();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  bump();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  bump();
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t align, std::size_t size) noexcept {
  bump();
  return __libc_memalign(align, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) noexcept {
  bump();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) noexcept {
  if (align < sizeof(void*) || (align & (align - 1)) != 0) return EINVAL;
  bump();
  void* p = __libc_memalign(align, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"
#endif
