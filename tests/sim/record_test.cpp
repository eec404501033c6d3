// A simulation written as a recording: the same seed gives the same bytes, the recording opens
// with the sensor reader, and its truth and depth equal the in-process frames.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sensor/recording.hpp"
#include "sim/record.hpp"
#include "support/data.hpp"

namespace tofnav::sim::test {
namespace {

std::string all_bytes(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::ostringstream out;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    out << std::filesystem::relative(f, dir).string() << '\n' << in.rdbuf();
  }
  return out.str();
}

SceneRequest small() {
  SceneRequest req;
  req.scene = "occlusion";
  req.frames = 3;
  req.preset = "pmd-224";
  return req;
}

TEST(Record, SameSeedSameBytesAndTheReaderAgrees) {
  const auto a = tofnav::test::scratch_dir("a"), b = tofnav::test::scratch_dir("b");
  for (const auto& dir : {a, b}) {
    auto src = make_simulated_source(small());
    ASSERT_TRUE(src) << src.error();
    int calls = 0;
    RecordOptions o;
    o.overwrite = true;
    o.progress = [&](int, int) { ++calls; };
    auto s = record_simulation(**src, dir, o);
    ASSERT_TRUE(s) << s.error();
    EXPECT_EQ(calls, 3);
  }
  const std::string bytes = all_bytes(a);
  EXPECT_EQ(bytes, all_bytes(b));
  EXPECT_GT(bytes.size(), 10000u);
  for (const char* f :
       {"recording.json", "groundtruth.jsonl", "simulation.json", "models/impactor.ply",
        "models/hand.ply", "depth/000000.png", "mask/000002.png", "color/000001.png"}) {
    EXPECT_TRUE(std::filesystem::exists(a / f)) << f;
  }
  auto rec = sensor::open_recording(a);
  ASSERT_TRUE(rec) << rec.error();
  EXPECT_TRUE((*rec)->problems().empty());
  auto src = make_simulated_source(small());
  ASSERT_TRUE(src);
  for (int i = 0; i < 3; ++i) {
    auto got = (*rec)->next();
    auto want = (*src)->next();
    ASSERT_TRUE(got && *got && want && *want);
    EXPECT_TRUE(got->value().depth == want->value().depth);
    EXPECT_TRUE(got->value().truth->mask == want->value().truth->mask);
    const auto& t = got->value().truth->objects.at("impactor");
    EXPECT_LT(
        (t.to_camera.matrix() - want->value().truth->objects.at("impactor").to_camera.matrix())
            .norm(),
        1e-9);
  }
  // Another seed: other bytes.
  const auto c = tofnav::test::scratch_dir("c");
  SceneRequest other = small();
  other.seed = 9;
  auto src2 = make_simulated_source(other);
  ASSERT_TRUE(src2);
  ASSERT_TRUE(record_simulation(**src2, c));
  EXPECT_NE(all_bytes(c), bytes);
}

TEST(Record, ARecordingSourceForwardsEveryFrameAndWritesTheSameBytes) {
  const auto whole = tofnav::test::scratch_dir("whole"), tee = tofnav::test::scratch_dir("tee");
  {
    auto src = make_simulated_source(small());
    ASSERT_TRUE(src) << src.error();
    RecordOptions o;
    o.overwrite = true;
    ASSERT_TRUE(record_simulation(**src, whole, o));
  }
  auto src = make_simulated_source(small());
  ASSERT_TRUE(src) << src.error();
  RecordOptions o;
  o.overwrite = true;
  auto recorded = make_recording_source(std::move(*src), tee, o);
  ASSERT_TRUE(recorded) << recorded.error();
  EXPECT_EQ((*recorded)->info().models.count("impactor"), 1u);
  EXPECT_TRUE(std::filesystem::exists((*recorded)->info().models.at("impactor")));
  auto reference = make_simulated_source(small());
  ASSERT_TRUE(reference);
  int frames = 0;
  while (auto frame = (*recorded)->next()) {
    ASSERT_TRUE(*frame) << frame->error();
    auto want = (*reference)->next();
    ASSERT_TRUE(want && *want);
    EXPECT_EQ(frame->value().index, want->value().index);
    EXPECT_TRUE(frame->value().depth == want->value().depth);
    ++frames;
  }
  EXPECT_EQ(frames, 3);
  EXPECT_FALSE((*recorded)->next()) << "the stream stays ended";
  // Finished at the end of the stream: the same recording as in one go.
  EXPECT_EQ(all_bytes(tee), all_bytes(whole));
}

TEST(Record, ARecordingSourceRefusesAnOccupiedFolder) {
  const auto dir = tofnav::test::scratch_dir("occupied");
  {
    auto src = make_simulated_source(small());
    ASSERT_TRUE(src);
    RecordOptions o;
    o.overwrite = true;
    ASSERT_TRUE(record_simulation(**src, dir, o));
  }
  auto src = make_simulated_source(small());
  ASSERT_TRUE(src);
  auto recorded = make_recording_source(std::move(*src), dir);  // overwrite = false
  ASSERT_FALSE(recorded);
  EXPECT_NE(recorded.error().find(dir.string()), std::string::npos) << recorded.error();
}

}  // namespace
}  // namespace tofnav::sim::test
