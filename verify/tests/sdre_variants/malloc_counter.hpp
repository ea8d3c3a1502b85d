// Heap-allocation counter for the SDRE-variant tests, at the malloc level so that it sees
// global operator new (libstdc++ routes it to malloc) and Eigen's aligned_malloc (which
// calls std::malloc directly). Under AddressSanitizer the sanitizer's malloc hook is used.
#pragma once

#include <cstdint>

namespace thetad::test {
[[nodiscard]] std::uint64_t malloc_count() noexcept;
}  // namespace thetad::test
