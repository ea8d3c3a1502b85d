// Counts global operator new calls in a test binary (the replaceable allocation
// functions of [new.delete] are defined in alloc_counter.cpp, which the test
// links); used to show that an online path does not allocate.
#pragma once

namespace thetad::test {
/// Number of operator new / new[] calls so far in this process.
long allocation_count() noexcept;
}  // namespace thetad::test
