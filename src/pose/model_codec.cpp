// Model <-> bytes for the model cache; see model_codec.hpp.
#include "pose/model_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <vector>

namespace tofnav::pose {
namespace {

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float) && sizeof(ModelPair) == 8);

constexpr char kMagic[8] = {'T', 'N', 'M', 'O', 'D', 'E', 'L', '\0'};
constexpr std::uint32_t kVersion = 1;
// magic, version, key, payload size, payload checksum (FNV-1a over words)
constexpr std::size_t kHeader = sizeof kMagic + 4 + 8 + 8 + 8;

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  /// Elements as their bytes (Eigen's fixed vectors: their floats, no padding).
  template <class T, class A>
  void put_vector(const std::vector<T, A>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty())
      out_.append(static_cast<const char*>(static_cast<const void*>(v.data())),
                  v.size() * sizeof(T));
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : in_(bytes) {}
  template <class T>
  bool get(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (in_.size() - at_ < sizeof v) return false;
    std::memcpy(&v, in_.data() + at_, sizeof v);
    at_ += sizeof v;
    return true;
  }
  template <class T, class A>
  bool get_vector(std::vector<T, A>& v) {
    std::uint64_t n = 0;
    return get(n) && get_array(v, n);
  }
  /// `n` elements (no count before them).
  template <class T, class A>
  bool get_array(std::vector<T, A>& v, std::uint64_t n) {
    if (n > (in_.size() - at_) / sizeof(T)) return false;
    v.resize(n);
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), in_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return true;
  }
  bool done() const { return at_ == in_.size(); }

 private:
  std::string_view in_;
  std::size_t at_ = 0;
};

struct Scalars {
  double anchor_radius_mm, centre[3], diameter, sample_step_mm, pair_min_mm, pair_max_mm,
      distance_step_mm, angle_step_rad, symmetry_axis[3], flat_radius_mm, flat_share;
  std::int64_t anchor_verify_points, pair_count, pair_first_points;
  std::uint8_t symmetric;
};

Scalars scalars_of(const Model& m) {
  Scalars s{};
  s.anchor_radius_mm = m.anchor_radius_mm;
  for (int k = 0; k < 3; ++k) s.centre[k] = m.centre[k], s.symmetry_axis[k] = m.symmetry_axis[k];
  s.diameter = m.diameter;
  s.sample_step_mm = m.sample_step_mm;
  s.pair_min_mm = m.pair_min_mm;
  s.pair_max_mm = m.pair_max_mm;
  s.distance_step_mm = m.distance_step_mm;
  s.angle_step_rad = m.angle_step_rad;
  s.flat_radius_mm = m.flat_radius_mm;
  s.flat_share = m.flat_share;
  s.anchor_verify_points = m.anchor_verify_points;
  s.pair_count = std::int64_t(m.pair_count);
  s.pair_first_points = std::int64_t(m.pair_first_points);
  s.symmetric = m.symmetric ? 1 : 0;
  return s;
}

/// The scalars into `m`; false when one is out of its range (steps and sizes positive, finite).
bool apply_scalars(const Scalars& s, Model& m) {
  const double all[] = {s.anchor_radius_mm, s.centre[0],        s.centre[1],
                        s.centre[2],        s.diameter,         s.sample_step_mm,
                        s.pair_min_mm,      s.pair_max_mm,      s.distance_step_mm,
                        s.angle_step_rad,   s.symmetry_axis[0], s.symmetry_axis[1],
                        s.symmetry_axis[2], s.flat_radius_mm,   s.flat_share};
  for (double v : all)
    if (!std::isfinite(v)) return false;
  if (!(s.diameter > 0 && s.sample_step_mm > 0 && s.distance_step_mm > 0 && s.angle_step_rad > 0 &&
        s.pair_min_mm >= 0 && s.pair_max_mm >= s.pair_min_mm && s.anchor_verify_points >= 0 &&
        s.pair_count >= 0 && s.pair_first_points >= 0 && s.symmetric <= 1)) {
    return false;
  }
  m.anchor_radius_mm = s.anchor_radius_mm;
  m.centre = {s.centre[0], s.centre[1], s.centre[2]};
  m.symmetry_axis = {s.symmetry_axis[0], s.symmetry_axis[1], s.symmetry_axis[2]};
  m.diameter = s.diameter;
  m.sample_step_mm = s.sample_step_mm;
  m.pair_min_mm = s.pair_min_mm;
  m.pair_max_mm = s.pair_max_mm;
  m.distance_step_mm = s.distance_step_mm;
  m.angle_step_rad = s.angle_step_rad;
  m.flat_radius_mm = s.flat_radius_mm;
  m.flat_share = s.flat_share;
  m.anchor_verify_points = int(std::min<std::int64_t>(s.anchor_verify_points, 1 << 30));
  m.pair_count = std::size_t(s.pair_count);
  m.pair_first_points = std::size_t(s.pair_first_points);
  m.symmetric = s.symmetric == 1;
  return true;
}

/// The pair table as sorted keys, per-key counts and the pairs in key order.
void put_pairs(const Model& m, Writer& w) {
  w.put_vector(m.pairs.keys());
  w.put_vector(m.pairs.counts());
  w.put_vector(m.pairs.pairs());
}

bool get_pairs(Reader& r, Model& m) {
  std::vector<std::uint32_t> keys, counts;
  ModelPairs pairs;
  if (!r.get_vector(keys) || !r.get_vector(counts) || !r.get_vector(pairs)) return false;
  const auto n = std::uint32_t(m.points.size());
  for (const ModelPair& p : pairs)
    if (p.i >= n || p.j >= n) return false;
  auto table = PairTable::from_parts(std::move(keys), counts, std::move(pairs));
  if (!table) return false;  // keys out of order or repeated, counts not the pairs
  m.pairs = std::move(*table);
  return true;
}

/// Per-point arrays of one size, finite, unit normals, indices in range.
bool consistent(const Model& m) {
  const std::size_t n = m.points.size();
  if (n < 3 || m.normals.size() != n || m.outer.size() != n || m.anchor.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!m.points[i].allFinite() || !m.normals[i].allFinite()) return false;
    if (std::abs(m.normals[i].squaredNorm() - 1.0f) > 1e-3f) return false;
    if (m.outer[i] > 1 || m.anchor[i] > 1) return false;
  }
  for (std::uint32_t i : m.verify_points)
    if (i >= n) return false;
  return !m.verify_points.empty() && !m.pairs.empty();
}

}  // namespace

std::uint64_t checksum64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  std::size_t at = 0;
  for (; at + 8 <= bytes.size(); at += 8) {
    std::uint64_t word;
    std::memcpy(&word, bytes.data() + at, 8);
    h = (h ^ word) * 0x100000001b3ull;
  }
  for (; at < bytes.size(); ++at)
    h = (h ^ static_cast<unsigned char>(bytes[at])) * 0x100000001b3ull;
  return h;
}

std::string encode_model(const Model& m, std::uint64_t key) {
  Writer payload;
  payload.put(scalars_of(m));
  payload.put_vector(m.points);
  payload.put_vector(m.normals);
  payload.put_vector(m.verify_points);
  payload.put_vector(m.outer);
  payload.put_vector(m.anchor);
  put_pairs(m, payload);
  Writer out;
  out.bytes().append(kMagic, sizeof kMagic);
  out.put(kVersion);
  out.put(key);
  out.put<std::uint64_t>(payload.bytes().size());
  out.put(checksum64(payload.bytes()));
  out.bytes() += payload.bytes();
  return std::move(out.bytes());
}

Result<Model> decode_model(std::string_view bytes, std::uint64_t key, std::string_view source) {
  const std::string where = std::string(source) + ": ";
  if (bytes.size() < kHeader || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return fail(where + "not a tofnav model cache file (no magic)");
  }
  Reader header(bytes.substr(sizeof kMagic, kHeader - sizeof kMagic));
  std::uint32_t version = 0;
  std::uint64_t stored_key = 0, size = 0, checksum = 0;
  (void)(header.get(version) && header.get(stored_key) && header.get(size) && header.get(checksum));
  if (version != kVersion) return fail(where + "format version " + std::to_string(version));
  if (stored_key != key) return fail(where + "built from another mesh or parameters (key)");
  const std::string_view payload = bytes.substr(kHeader);
  if (payload.size() != size) return fail(where + "truncated (payload size)");
  if (checksum64(payload) != checksum) return fail(where + "corrupt (checksum)");
  Reader r(payload);
  Model m;
  Scalars s{};
  if (!r.get(s) || !apply_scalars(s, m)) return fail(where + "bad model scalars");
  if (!r.get_vector(m.points) || !r.get_vector(m.normals) || !r.get_vector(m.verify_points) ||
      !r.get_vector(m.outer) || !r.get_vector(m.anchor) || !get_pairs(r, m) || !r.done()) {
    return fail(where + "bad model arrays");
  }
  if (!consistent(m)) return fail(where + "inconsistent model (sizes, indices or normals)");
  return m;
}

}  // namespace tofnav::pose
