// core/src/lapack_backend.cpp -- see thetad/lapack_backend.hpp.
//
// The implementation is identified by where its symbols live, not by what the linker was
// told at build time: dlsym(RTLD_DEFAULT) gives the address the process actually calls for
// dgemm_ / dgees_, and /proc/self/maps names the file mapped at that address. Optional
// entry points of each implementation (openblas_get_config, ...) are looked up the same way,
// so nothing here links against any particular BLAS.
#include "thetad/lapack_backend.hpp"

#include <dlfcn.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace thetad {
namespace {

// A function pointer from dlsym without the object-to-function pointer cast ISO C++ leaves
// conditionally supported (POSIX guarantees the representation).
template <class Fn>
Fn lookup(const char* name) noexcept {
  void* p = dlsym(RTLD_DEFAULT, name);
  Fn f = nullptr;
  static_assert(sizeof(f) == sizeof(p));
  std::memcpy(&f, &p, sizeof(f));
  return f;
}

// The file mapped at `address` in this process (/proc/self/maps), symlinks resolved.
std::string mapped_object(const void* address) {
  if (address == nullptr) return {};
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    // start-end perms offset dev inode [path]
    unsigned long long lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%llx-%llx", &lo, &hi) != 2) continue;
    if (a < lo || a >= hi) continue;
    const auto slash = line.find('/');
    if (slash == std::string::npos) return {};
    const std::string path = line.substr(slash);
    std::error_code ec;
    const auto canonical = std::filesystem::canonical(path, ec);
    return ec ? path : canonical.string();
  }
  return {};
}

bool contains(std::string_view s, std::string_view what) { return s.find(what) != std::string_view::npos; }

std::string lapack_version() {
  using Ilaver = void (*)(int*, int*, int*);
  const auto ilaver = lookup<Ilaver>("ilaver_");
  if (ilaver == nullptr) return {};
  int major = 0, minor = 0, patch = 0;
  ilaver(&major, &minor, &patch);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}

}  // namespace

LapackBackend loaded_lapack_backend() noexcept {
  LapackBackend b;
  b.family = "unknown";
  try {
    b.blas_object = mapped_object(dlsym(RTLD_DEFAULT, "dgemm_"));
    b.lapack_object = mapped_object(dlsym(RTLD_DEFAULT, "dgees_"));
    const std::string lapack_ver = lapack_version();
    const std::string lapack_note = lapack_ver.empty() ? std::string() : ", LAPACK " + lapack_ver;

    using GetConfig = char* (*)();
    using GetInt = int (*)();
    if (const auto cfg = lookup<GetConfig>("openblas_get_config"); cfg != nullptr) {
      b.family = "openblas";
      b.config = cfg();
      const auto parallel = lookup<GetInt>("openblas_get_parallel");
      const auto nthreads = lookup<GetInt>("openblas_get_num_threads");
      b.threads = nthreads != nullptr ? nthreads() : -1;
      const int mode = parallel != nullptr ? parallel() : -1;
      const char* build = mode == 0 ? "serial" : mode == 1 ? "pthread" : mode == 2 ? "OpenMP" : "unknown";
      std::string version = b.config;
      // openblas_get_config() starts "OpenBLAS <version> ..."; keep the first two words.
      if (const auto sp = version.find(' ', version.find(' ') + 1); sp != std::string::npos) version.resize(sp);
      b.description = version + " (" + build + " build" + lapack_note + "), " + std::to_string(b.threads) +
                      (b.threads == 1 ? " thread" : " threads");
    } else if (const auto blis = lookup<GetConfig>("bli_info_get_version_str"); blis != nullptr) {
      b.family = "blis";
      b.config = blis();
      b.description = "BLIS " + b.config + lapack_note;
    } else if (lookup<void (*)(char*, int)>("MKL_Get_Version_String") != nullptr) {
      b.family = "mkl";
      char buf[256] = {};
      lookup<void (*)(char*, int)>("MKL_Get_Version_String")(buf, sizeof(buf) - 1);
      b.config = buf;
      b.description = b.config;
    } else if (contains(b.blas_object, "atlas")) {
      b.family = "atlas";
      b.description = "ATLAS" + lapack_note;
    } else if (contains(b.blas_object, "/blas/libblas.so") || contains(b.blas_object, "/libblas.so.3")) {
      // Debian's Netlib build lives in .../blas/libblas.so.3.x and .../lapack/liblapack.so.3.x.
      b.family = "reference";
      b.threads = 1;
      b.description = "reference BLAS/LAPACK (Netlib" + lapack_note + "), single-threaded";
    } else {
      b.description = "unidentified BLAS" + lapack_note;
    }
  } catch (...) {
    // Out of memory while formatting: keep what was found.
  }
  return b;
}

std::string describe(const LapackBackend& backend) {
  std::ostringstream os;
  os << backend.description << "; BLAS " << (backend.blas_object.empty() ? "(not found)" : backend.blas_object)
     << "; LAPACK " << (backend.lapack_object.empty() ? "(not found)" : backend.lapack_object);
  return os.str();
}

bool limit_lapack_threads(int threads) noexcept {
  if (threads < 1) threads = 1;
  bool handled = false;
  if (const auto f = lookup<void (*)(int)>("openblas_set_num_threads"); f != nullptr) {
    f(threads);
    handled = true;
  }
  if (const auto f = lookup<void (*)(long)>("bli_thread_set_num_threads"); f != nullptr) {
    f(threads);
    handled = true;
  }
  if (const auto f = lookup<void (*)(int)>("MKL_Set_Num_Threads"); f != nullptr) {
    f(threads);
    handled = true;
  }
  if (handled) return true;
  // No thread control found: fine for the single-threaded reference implementation.
  const LapackBackend b = loaded_lapack_backend();
  return b.family == "reference";
}

}  // namespace thetad
