#pragma once
// Private to sensor: whole-file reads and writes with errors that name the file.

#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.hpp"

namespace tofnav::sensor {

/// The first `max_bytes` of a regular file (symlinks followed); "missing", "is a folder", "not
/// a regular file" (devices, FIFOs: never opened in a way that waits), "cannot read" errors.
Result<std::vector<std::uint8_t>> read_file(
    const std::filesystem::path& path,
    std::size_t max_bytes = std::numeric_limits<std::size_t>::max());
/// The whole of a regular file, refused when it holds more than `limit_bytes` ("larger than
/// `what` can be").
Result<std::vector<std::uint8_t>> read_whole_file(const std::filesystem::path& path,
                                                  std::size_t limit_bytes, const std::string& what);
/// A text file of at most `limit_bytes` (default 256 MiB).
Result<std::string> read_text_file(const std::filesystem::path& path,
                                   std::size_t limit_bytes = std::size_t{256} << 20);

/// FNV-1a 64 of `bytes`, continuing from `hash` (start: kFnvOffset); content ids of recordings.
constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;
std::uint64_t fnv1a64(std::span<const std::uint8_t> bytes, std::uint64_t hash = kFnvOffset);
std::string hex64(std::uint64_t v);

Status write_file(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
/// Writes `path.tmp` then renames it over `path`: readers see the old or the new file, whole.
Status write_file_atomic(const std::filesystem::path& path, std::string_view text);

}  // namespace tofnav::sensor
