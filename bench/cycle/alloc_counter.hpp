// Heap-allocation counting for the benchmark binaries. The counter sits at the malloc
// level (glibc's malloc family is interposed and forwarded to __libc_*), so it sees
// every global operator new (libstdc++'s operator new calls malloc) *and* Eigen's
// aligned_malloc, which calls std::malloc directly and would be invisible to an
// operator-new-only counter. Under AddressSanitizer the sanitizer's malloc hooks are
// used instead. The θ-D online law must show 0 per control cycle.
#pragma once

#include <cstdint>

namespace thetad::bench {

/// Number of heap allocations (malloc/calloc/realloc/aligned forms) since process start.
[[nodiscard]] std::uint64_t allocation_count() noexcept;

}  // namespace thetad::bench
