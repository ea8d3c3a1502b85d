#include "thetad/verify/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace thetad::verify {
namespace fs = std::filesystem;

namespace {
constexpr std::string_view kTmpTag = ".tmp-";

void remove_quietly(const fs::path& p) noexcept {
  std::error_code ec;
  fs::remove(p, ec);
}

void rename_or_throw(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    remove_quietly(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
}

void ensure_parent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error("cannot create directory " + parent.string() + ": " + ec.message());
}
}  // namespace

fs::path temporary_sibling(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  const unsigned long n = counter.fetch_add(1, std::memory_order_relaxed);
  fs::path tmp = path;
  tmp += std::string(kTmpTag) + std::to_string(static_cast<long>(::getpid())) + "-" + std::to_string(n);
  return tmp;
}

bool is_temporary_name(std::string_view name) { return name.find(kTmpTag) != std::string_view::npos; }

void write_file_atomic(const fs::path& path, std::string_view content) {
  ensure_parent(path);
  const fs::path tmp = temporary_sibling(path);
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (f == nullptr) throw std::runtime_error("cannot open " + tmp.string() + " for writing");
    const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size();
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) {
      remove_quietly(tmp);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  rename_or_throw(tmp, path);
}

void write_file_atomic_via(const fs::path& path, const std::function<void(const fs::path& tmp)>& produce) {
  ensure_parent(path);
  const fs::path tmp = temporary_sibling(path);
  try {
    produce(tmp);
  } catch (...) {
    remove_quietly(tmp);
    throw;
  }
  std::error_code ec;
  if (!fs::is_regular_file(tmp, ec)) throw std::runtime_error("writer produced no file for " + path.string());
  rename_or_throw(tmp, path);
}

}  // namespace thetad::verify
