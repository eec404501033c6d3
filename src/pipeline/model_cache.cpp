// The model cache of `tofnav match`; see model_cache.hpp.
#include "pipeline/model_cache.hpp"

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <utility>

#include "core/huge_pages.hpp"
#include "pose/model_codec.hpp"

namespace tofnav::pipeline {
namespace {

class Hash {
 public:
  void bytes(std::string_view b) {
    for (unsigned char c : b) h_ = (h_ ^ c) * 0x100000001b3ull;
  }
  template <class T>
  void value(const T& v) {
    bytes({reinterpret_cast<const char*>(&v), sizeof v});
  }
  std::uint64_t get() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

/// A whole file (at most 4 GiB) in huge-page memory (a cached model is megabytes, and one
/// page fault per 4 KiB page cost more than the reading); nothing when it cannot be read. The
/// file is read, not mapped: a file cut short while it is read gives a short read, never a
/// SIGBUS.
std::optional<HugeBytes> slurp(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > (std::uintmax_t{1} << 32)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  HugeBytes b{std::size_t(size)};
  if (b.data() == nullptr) return std::nullopt;
  in.read(b.data(), std::streamsize(size));
  if (std::size_t(in.gcount()) != size) return std::nullopt;
  return b;
}

/// Written to a temporary name beside it, then renamed: a reader sees no entry or a whole one.
std::string store(const std::filesystem::path& file, const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  if (ec) return file.parent_path().string() + ": cannot create (" + ec.message() + ")";
  auto tmp = file;
  tmp += ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return tmp.string() + ": cannot write";
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return file.string() + ": cannot replace";
  }
  return "";
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::filesystem::path default_model_cache_dir() {
  const passwd* user = ::getpwuid(::getuid());
  if (user == nullptr || user->pw_dir == nullptr || user->pw_dir[0] == '\0') return {};
  return std::filesystem::path(user->pw_dir) / ".cache" / "tofnav";
}

std::uint64_t model_cache_key(std::string_view mesh_bytes, double scale, const pose::ModelParams& p,
                              const Eigen::Vector3f& viewpoint) {
  Hash h;
  h.value(kModelBuilderVersion);
  h.value(std::uint64_t(mesh_bytes.size()));
  h.bytes(mesh_bytes);
  for (double v : {scale, p.sample_step_mm, p.pair_min_frac, p.pair_max_frac, p.angle_step_deg,
                   p.distance_step_mm, p.verify_step_mm, p.flat_radius_frac,
                   p.symmetric_slice_steps, p.anchor_radius_frac}) {
    h.value(v);
  }
  h.value(std::uint8_t(p.symmetric_about_z));
  for (int k = 0; k < 3; ++k) h.value(viewpoint[k]);
  return h.get();
}

std::filesystem::path model_cache_file(const std::filesystem::path& dir, std::uint64_t key) {
  char name[40];
  std::snprintf(name, sizeof name, "model-%016llx.bin", static_cast<unsigned long long>(key));
  return dir / name;
}

Result<CachedModel> prepare_match_model(const std::filesystem::path& mesh_file,
                                        const geometry::Mesh& mesh, double scale,
                                        const pose::CloudMatchParams& params,
                                        const std::filesystem::path& cache_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  CachedModel out;
  std::filesystem::path file;
  std::uint64_t key = 0;
  if (!cache_dir.empty()) {
    if (const auto mesh_bytes = slurp(mesh_file)) {
      key = model_cache_key(mesh_bytes->view(), scale,
                            pose::resolved_model_params(mesh, scale, params), params.viewpoint);
      file = model_cache_file(cache_dir, key);
    } else {
      out.note = mesh_file.string() + ": cannot read it again for the cache key";
    }
  }
  if (!file.empty()) {
    if (const auto bytes = slurp(file)) {
      auto decoded = pose::decode_model(bytes->view(), key, file.string());
      if (decoded) {
        out.model = std::move(*decoded);
        out.hit = true;
        out.ms = ms_since(t0);
        return out;
      }
      out.note = decoded.error() + "; rebuilt";
    }
  }
  auto built = pose::build_match_model(mesh, scale, params);
  if (!built) return built.take_error();
  out.model = std::move(*built);
  if (!file.empty()) {
    const std::string problem = store(file, pose::encode_model(out.model, key));
    if (!problem.empty()) out.note += (out.note.empty() ? "" : "; ") + problem;
  }
  out.ms = ms_since(t0);
  return out;
}

}  // namespace tofnav::pipeline
