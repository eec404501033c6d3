// The model cache of `tofnav match` (pipeline/model_cache.hpp, pose/model_codec.hpp) on the UWA
// parasaurolophus: a hit gives the model and the pose of no cache at all, the key follows the
// mesh's bytes and the parameters, and a truncated, corrupt, foreign or hostile entry is
// rebuilt (the decoder refuses it), never trusted.
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "io/mesh_io.hpp"
#include "pipeline/model_cache.hpp"
#include "pose/model_codec.hpp"
#include "support/data.hpp"

namespace tofnav::pipeline {
namespace {

namespace fs = std::filesystem;

struct ModelCache : ::testing::Test {
  static void SetUpTestSuite() {
    path = new fs::path(test::data_file("uwa-parasaurolophus-model/parasaurolophus_6700.ply"));
    auto m = io::read_mesh(*path);
    ASSERT_TRUE(m.ok()) << m.error();
    mesh = new geometry::Mesh(std::move(*m));
    auto built = pose::build_match_model(*mesh, 1, {});
    ASSERT_TRUE(built.ok()) << built.error();
    reference = new pose::Model(std::move(*built));
  }
  static void TearDownTestSuite() {
    delete path;
    delete mesh;
    delete reference;
  }
  CachedModel prepare(const fs::path& dir, const pose::CloudMatchParams& params = {}) {
    auto r = prepare_match_model(*path, *mesh, 1, params, dir);
    EXPECT_TRUE(r.ok()) << r.error();
    return r.ok() ? std::move(*r) : CachedModel{};
  }
  /// The one entry in `dir`.
  static fs::path entry(const fs::path& dir) {
    fs::path found;
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir)) found = e.path(), ++n;
    EXPECT_EQ(n, 1);
    return found;
  }
  static inline fs::path* path = nullptr;
  static inline geometry::Mesh* mesh = nullptr;
  static inline pose::Model* reference = nullptr;
};

void expect_same_model(const pose::Model& a, const pose::Model& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.verify_points, b.verify_points);
  EXPECT_EQ(a.outer, b.outer);
  EXPECT_EQ(a.anchor, b.anchor);
  EXPECT_EQ(a.centre, b.centre);
  EXPECT_EQ(a.diameter, b.diameter);
  EXPECT_EQ(a.sample_step_mm, b.sample_step_mm);
  EXPECT_EQ(a.pair_min_mm, b.pair_min_mm);
  EXPECT_EQ(a.pair_max_mm, b.pair_max_mm);
  EXPECT_EQ(a.distance_step_mm, b.distance_step_mm);
  EXPECT_EQ(a.angle_step_rad, b.angle_step_rad);
  EXPECT_EQ(a.symmetric, b.symmetric);
  EXPECT_EQ(a.pair_count, b.pair_count);
  EXPECT_EQ(a.flat_share, b.flat_share);
  ASSERT_EQ(a.pairs.key_count(), b.pairs.key_count());
  for (std::size_t k = 0; k < a.pairs.key_count(); ++k) {
    const std::uint32_t key = a.pairs.keys()[k];
    const auto list = a.pairs.bucket(k);
    const auto other = b.pairs.find(key);
    ASSERT_EQ(list.size(), other.size()) << key;
    for (std::size_t i = 0; i < list.size(); ++i) {
      EXPECT_EQ(list[i].i, other[i].i);
      EXPECT_EQ(list[i].j, other[i].j);
    }
  }
}

TEST_F(ModelCache, AHitGivesTheBuiltModelAndTheSamePoseAsNoCache) {
  const fs::path dir = test::scratch_dir("cache");
  const CachedModel first = prepare(dir);
  EXPECT_FALSE(first.hit);
  EXPECT_EQ(first.note, "");
  const CachedModel second = prepare(dir);
  ASSERT_TRUE(second.hit) << second.note;
  expect_same_model(second.model, *reference);

  const auto scene = io::read_mesh(test::data_file("uwa-scene-rs1/rs1_normals.ply"));
  ASSERT_TRUE(scene.ok()) << scene.error();
  pose::CloudMatchParams params;
  auto uncached = pose::match_cloud(*mesh, 1, *scene, 1, params);
  auto cached = pose::match_cloud(second.model, *scene, 1, params);
  ASSERT_TRUE(uncached.ok() && cached.ok());
  ASSERT_TRUE(uncached->detection.found);
  EXPECT_EQ(cached->detection.model_to_scene.matrix(), uncached->detection.model_to_scene.matrix());
  EXPECT_EQ(cached->detection.hypotheses, uncached->detection.hypotheses);
}

TEST_F(ModelCache, AChangedModelParameterIsAnotherEntry) {
  const fs::path dir = test::scratch_dir("cache");
  EXPECT_FALSE(prepare(dir).hit);
  EXPECT_TRUE(prepare(dir).hit);
  pose::CloudMatchParams coarser;
  coarser.model.angle_step_deg = 15;
  const CachedModel other = prepare(dir, coarser);
  EXPECT_FALSE(other.hit);
  EXPECT_EQ(other.model.angle_step_rad, 15 * M_PI / 180);
  EXPECT_TRUE(prepare(dir, coarser).hit);
  pose::CloudMatchParams thinner;  // the verify step comes from this factor: also in the key
  thinner.verify_step_factor = 3.5;
  EXPECT_FALSE(prepare(dir, thinner).hit);
  EXPECT_TRUE(prepare(dir).hit);  // the first entry is still there
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 3);
}

TEST_F(ModelCache, TheKeyFollowsTheMeshBytesScaleAndViewpoint) {
  const pose::ModelParams p = pose::resolved_model_params(*mesh, 1, {});
  const std::uint64_t key = model_cache_key("abc", 1, p, Eigen::Vector3f::Zero());
  EXPECT_EQ(key, model_cache_key("abc", 1, p, Eigen::Vector3f::Zero()));
  EXPECT_NE(key, model_cache_key("abd", 1, p, Eigen::Vector3f::Zero()));
  EXPECT_NE(key, model_cache_key("abc", 1000, p, Eigen::Vector3f::Zero()));
  EXPECT_NE(key, model_cache_key("abc", 1, p, Eigen::Vector3f(0, 0, 1)));
  pose::ModelParams q = p;
  q.symmetric_about_z = !q.symmetric_about_z;
  EXPECT_NE(key, model_cache_key("abc", 1, q, Eigen::Vector3f::Zero()));
}

/// Rewrites the entry with `damage` applied, then checks it is rebuilt (and good again after).
template <class Damage>
void expect_rebuilt(ModelCache& t, const fs::path& dir, Damage damage, const std::string& why) {
  const fs::path file = ModelCache::entry(dir);
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  damage(bytes);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  const CachedModel rebuilt = t.prepare(dir);
  EXPECT_FALSE(rebuilt.hit);
  EXPECT_NE(rebuilt.note.find(why), std::string::npos) << rebuilt.note;
  expect_same_model(rebuilt.model, *ModelCache::reference);
  EXPECT_TRUE(t.prepare(dir).hit);  // rewritten whole
}

TEST_F(ModelCache, ATruncatedCorruptOrForeignEntryIsRebuilt) {
  const fs::path dir = test::scratch_dir("cache");
  EXPECT_FALSE(prepare(dir).hit);
  expect_rebuilt(
      *this, dir, [](std::string& b) { b.resize(b.size() / 2); }, "truncated");
  expect_rebuilt(
      *this, dir, [](std::string& b) { b.resize(10); }, "no magic");
  expect_rebuilt(
      *this, dir, [](std::string& b) { b[b.size() / 3] ^= 0x10; }, "corrupt");
  expect_rebuilt(
      *this, dir, [](std::string& b) { b[14] ^= 1; }, "another mesh");  // the key
  expect_rebuilt(
      *this, dir, [](std::string& b) { b.clear(); }, "no magic");
}

TEST_F(ModelCache, AnUnwritableFolderIsANoteNotAnError) {
  const fs::path dir = test::scratch_dir("cache");
  std::ofstream(dir / "file") << "x";
  const CachedModel m = prepare(dir / "file" / "below");  // a file where a folder should be
  EXPECT_FALSE(m.hit);
  EXPECT_NE(m.note, "");
  expect_same_model(m.model, *reference);
}

// Models that pass the checksum (encode_model writes a valid one) but break an invariant the
// detector relies on: the decoder refuses each.
TEST_F(ModelCache, TheDecoderRefusesAWellChecksummedHostileModel) {
  const auto refused = [](const pose::Model& m, const char* what) {
    const auto r = pose::decode_model(pose::encode_model(m, 7), 7, "hostile");
    EXPECT_FALSE(r.ok()) << what;
  };
  pose::Model m = *reference;
  pose::ModelPairs pairs = m.pairs.pairs();
  pairs.front().j = std::uint32_t(m.points.size());
  m.pairs = *pose::PairTable::from_parts(m.pairs.keys(), m.pairs.counts(), pairs);
  refused(m, "pair index out of range");
  m = *reference;
  m.verify_points.back() = std::uint32_t(m.points.size()) + 5;
  refused(m, "verify index out of range");
  m = *reference;
  m.points[3].x() = std::numeric_limits<float>::quiet_NaN();
  refused(m, "NaN point");
  m = *reference;
  m.normals[1] *= 2;
  refused(m, "normal not unit");
  m = *reference;
  m.outer.pop_back();
  refused(m, "per-point array of another size");
  m = *reference;
  m.sample_step_mm = 0;
  refused(m, "zero step");
  m = *reference;
  m.pairs = pose::PairTable();
  refused(m, "no pairs");
  EXPECT_TRUE(pose::decode_model(pose::encode_model(*reference, 7), 7, "good").ok());
  EXPECT_FALSE(pose::decode_model(pose::encode_model(*reference, 7), 8, "stale").ok());
}

}  // namespace
}  // namespace tofnav::pipeline
