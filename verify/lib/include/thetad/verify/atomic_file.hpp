// Crash- and interrupt-safe file output for campaign results.
//
// A file is written to a temporary sibling ("<name>.tmp-<pid>-<n>") and then
// renamed over the target. rename(2) within one directory is atomic on POSIX
// file systems, so a reader (or a campaign killed mid-write) sees either the
// old file, no file, or the complete new file -- never a partial one. The data
// is not fsync'ed: this protects against a killed or crashed process, not
// against power loss (a campaign can simply be rerun).
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace thetad::verify {

/// Writes `content` to `path` atomically (temp file + rename). Creates missing
/// parent directories. Throws std::runtime_error naming the path on failure;
/// the temporary file is removed in that case.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Atomic write through a producer that writes the file at a given path (for
/// writers such as write_history_csv that take a path): `produce(tmp)` must
/// write the complete file at `tmp`; it is then renamed to `path`. Whatever
/// `produce` throws propagates after the temporary file is removed.
void write_file_atomic_via(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path& tmp)>& produce);

/// The temporary sibling name used for `path` (unique per process and call).
[[nodiscard]] std::filesystem::path temporary_sibling(const std::filesystem::path& path);

/// True if `name` is a temporary file left by an interrupted atomic write.
[[nodiscard]] bool is_temporary_name(std::string_view name);

}  // namespace thetad::verify
