// Heap-allocation counter shared by the tests that prove an online path allocates
// nothing (link the OBJECT library thetad_alloc_counter). It counts at the malloc level:
// glibc's malloc family is interposed and forwarded to __libc_*, so it sees every global
// operator new (libstdc++'s operator new calls malloc) *and* Eigen's aligned_malloc,
// which calls std::malloc directly and which an operator-new counter would miss. Under
// AddressSanitizer, which owns malloc, the sanitizer's malloc hook counts instead.
#pragma once

#include <cstdint>

namespace thetad::test {
/// Heap allocations (malloc, calloc, realloc, the aligned forms) since process start.
[[nodiscard]] std::uint64_t malloc_count() noexcept;
}  // namespace thetad::test
