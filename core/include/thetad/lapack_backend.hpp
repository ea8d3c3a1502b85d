// thetad/lapack_backend.hpp -- which BLAS/LAPACK this process runs, and keeping it
// single-threaded.
//
// Debian ships several implementations of libblas.so.3 / liblapack.so.3 (the Netlib
// reference, OpenBLAS in pthread / OpenMP / serial builds, BLIS, ATLAS, MKL) and selects
// one with update-alternatives, or per process with LD_LIBRARY_PATH. The same binary then
// runs different code for dgees/dgemm: results differ at the rounding level (amplified in
// closed loop) and per-cycle SDRE timings differ by integer factors. Every timing and every
// campaign therefore records what was actually loaded (docs: verify/README.md, "BLAS/LAPACK
// backends").
//
// The matrices of this project are tiny (n <= 18 in the Hamiltonian): a multithreaded BLAS
// gains nothing on them and, called from the campaign's OpenMP workers, its own thread pool
// competes with them (measured: 5.5x wall, a third of it in the kernel). The campaign and the
// tool call limit_lapack_threads(1) before they start workers.
#pragma once

#include <string>

namespace thetad {

/// What the running process resolved its BLAS and LAPACK symbols to.
struct LapackBackend {
  /// Family: "openblas", "reference" (Netlib), "blis", "mkl", "atlas", or "unknown".
  std::string family;
  /// Human-readable one-liner, e.g. "OpenBLAS 0.3.21 (pthread build), 2 threads".
  std::string description;
  /// Shared object providing dgemm_ (BLAS) and dgees_ (LAPACK): the file mapped into this
  /// process (its /proc/self/maps entry), symlinks resolved. Empty when not found.
  std::string blas_object;
  std::string lapack_object;
  /// The implementation's own configuration string where it has one (openblas_get_config()).
  std::string config;
  /// Threads the implementation will use per call, or -1 when it has no such control.
  int threads = -1;
};

/// Inspects the running process: which mapped shared object holds dgemm_ and dgees_, and
/// what that implementation says of itself. Reads /proc/self/maps; never throws (a field it
/// cannot determine stays empty / "unknown").
[[nodiscard]] LapackBackend loaded_lapack_backend() noexcept;

/// One line for --version, reports and logs: "<description>; BLAS <path>; LAPACK <path>".
[[nodiscard]] std::string describe(const LapackBackend& backend);

/// Asks the loaded implementation to use at most `threads` threads per call
/// (openblas_set_num_threads, bli_thread_set_num_threads, MKL_Set_Num_Threads, whichever
/// exists; the reference BLAS is single-threaded already). Returns true when an
/// implementation took the request or none is needed (reference), false when the loaded
/// library is threaded but offers no control this function knows. Never throws. Call it
/// before starting worker threads: it changes process-wide state.
bool limit_lapack_threads(int threads) noexcept;

}  // namespace thetad
