// Azure Kinect / Femto .mkv recordings: written with libavformat in the vendors' layout from
// tofnav frames, with the real Azure Kinect calibration of shared/data attached, read back.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <random>

#include "sensor/azure_kinect.hpp"
#include "sensor/mkv_source.hpp"
#include "sensor/recording.hpp"
#include "support/data.hpp"

namespace tofnav::sensor {
namespace {

const char* kCalibration = "azure-kinect-depth-ir-frames/TestCalibration.json";

/// Frames held in memory: the independent truth the file is compared with.
class VectorSource final : public FrameSource {
 public:
  VectorSource(SourceInfo info, std::vector<Frame> frames)
      : info_(std::move(info)), frames_(std::move(frames)) {}
  const SourceInfo& info() const override { return info_; }
  std::optional<Result<Frame>> next() override {
    if (at_ >= frames_.size()) return std::nullopt;
    return Result<Frame>(frames_[at_++]);
  }

 private:
  SourceInfo info_;
  std::vector<Frame> frames_;
  std::size_t at_ = 0;
};

SourceInfo azure_info(int w, int h) {
  SourceInfo info;
  info.rig.depth.width = w;
  info.rig.depth.height = h;
  info.rig.depth.fx = info.rig.depth.fy = 500;
  info.rig.depth.cx = w / 2.0;
  info.rig.depth.cy = h / 2.0;
  info.rig.depth_unit_mm = 1.0;
  return info;
}

/// Depth with holes and both extremes, IR over the whole 16-bit range.
std::vector<Frame> frames(int w, int h, int n, double period_ms, bool ir = true) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> v16(0, 65535);
  std::vector<Frame> out;
  for (int i = 0; i < n; ++i) {
    Frame f;
    f.index = i;
    f.t_ms = period_ms * i;
    f.depth = DepthImage(w, h);
    for (auto& d : f.depth.pixels) d = static_cast<std::uint16_t>(v16(rng) % 5 == 0 ? 0 : v16(rng));
    f.depth.pixels.front() = 65535;
    f.depth.pixels.back() = 1;
    if (ir) {
      f.amplitude = Image16(w, h);
      for (auto& a : f.amplitude.pixels) a = static_cast<std::uint16_t>(v16(rng));
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<Frame> read_all(FrameSource& source, std::vector<std::string>& errors) {
  std::vector<Frame> out;
  while (auto f = source.next()) {
    if (*f)
      out.push_back(std::move(f->value()));
    else
      errors.push_back(f->error());
  }
  return out;
}

std::filesystem::path write_mkv(const std::vector<Frame>& in, int w, int h,
                                const std::filesystem::path& out, bool calibration = true) {
  VectorSource source(azure_info(w, h), in);
  MkvWriteOptions options;
  if (calibration) options.calibration = test::data_file(kCalibration);
  auto summary = write_azure_mkv(source, out, options);
  EXPECT_TRUE(summary) << summary.error();
  if (summary) {
    EXPECT_EQ(summary->frames, static_cast<int>(in.size()));
  }
  return out;
}

TEST(AzureMkv, FramesTimestampsAndPixelsSurviveTheRoundTrip) {
  const auto in = frames(640, 576, 5, 33.0);
  const auto file = write_mkv(in, 640, 576, test::scratch_dir("mkv") / "capture.mkv");
  auto source = open_source(file);
  ASSERT_TRUE(source) << source.error();
  std::vector<std::string> errors;
  const auto out = read_all(**source, errors);
  EXPECT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].index, in[i].index);
    EXPECT_EQ(out[i].t_ms, in[i].t_ms);
    EXPECT_TRUE(out[i].depth == in[i].depth) << "frame " << i;
    EXPECT_TRUE(out[i].amplitude == in[i].amplitude) << "frame " << i;
  }
}

TEST(AzureMkv, TheDepthCameraIsTheAttachedCalibrationsForTheMode) {
  const auto in = frames(320, 288, 1, 0.0);
  const auto file = write_mkv(in, 320, 288, test::scratch_dir("mkv") / "binned.mkv");
  auto source = open_mkv(file);
  ASSERT_TRUE(source) << source.error();
  auto raw = read_azure_depth_intrinsics(test::data_file(kCalibration));
  ASSERT_TRUE(raw) << raw.error();
  auto fit = fit_azure_depth_camera(*raw, 320, 288);
  ASSERT_TRUE(fit) << fit.error();
  EXPECT_EQ((*source)->info().rig.depth, fit->camera);
  EXPECT_EQ((*source)->info().rig.depth_unit_mm, 1.0);
  EXPECT_NE((*source)->info().description.find("NFOV_2X2BINNED"), std::string::npos)
      << (*source)->info().description;
}

// The bytes themselves, not libavformat's reading of them: the names, codec and tags the
// vendors document, and big-endian pixels.
TEST(AzureMkv, TheFileHasTheVendorsTrackNamesCodecAndAttachment) {
  auto in = frames(512, 512, 1, 0.0);
  in[0].depth.pixels[1] = 0x1234;
  const auto file = write_mkv(in, 512, 512, test::scratch_dir("mkv") / "wfov.mkv");
  const std::string bytes = bytes_of(file);
  for (const char* s : {"V_MS/VFW/FOURCC", "b16g", "DEPTH", "IR", "calibration.json",
                        "K4A_DEPTH_MODE", "WFOV_2X2BINNED", "K4A_IR_MODE", "ACTIVE",
                        "K4A_CALIBRATION_FILE", "CalibrationInformation"})
    EXPECT_NE(bytes.find(s), std::string::npos) << s;
  const std::string be = {'\xff', '\xff', '\x12', '\x34'};  // pixels 0 and 1, big-endian
  EXPECT_NE(bytes.find(be), std::string::npos);
}

TEST(AzureMkv, TimestampsAreRoundedToTheMuxersMillisecondsAndSaySo) {
  const auto in = frames(320, 288, 4, 1000.0 / 30.0, false);
  VectorSource source(azure_info(320, 288), in);
  const auto file = test::scratch_dir("mkv") / "30fps.mkv";
  auto summary = write_azure_mkv(source, file, {.calibration = test::data_file(kCalibration)});
  ASSERT_TRUE(summary) << summary.error();
  EXPECT_NEAR(summary->max_time_rounding_ms, 1.0 / 3.0, 1e-9);
  EXPECT_EQ(summary->ir_frames, 0);
  auto back = open_mkv(file);
  ASSERT_TRUE(back) << back.error();
  std::vector<std::string> errors;
  const auto out = read_all(**back, errors);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out[1].t_ms, 33.0);
  EXPECT_EQ(out[2].t_ms, 67.0);
  EXPECT_TRUE(out[3].amplitude.empty());
}

TEST(AzureMkv, AFileWithoutCalibrationIsRefusedNamingFileAndProblem) {
  const auto file =
      write_mkv(frames(640, 576, 1, 0.0), 640, 576, test::scratch_dir("mkv") / "nocal.mkv", false);
  auto source = open_source(file);
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().find(file.string() + ": no calibration.json attachment"),
            std::string::npos)
      << source.error();
}

TEST(AzureMkv, ATruncatedFileGivesItsWholeFramesThenSaysItIsTruncated) {
  const auto dir = test::scratch_dir("mkv");
  const auto in = frames(320, 288, 6, 40.0);
  const std::string whole = bytes_of(write_mkv(in, 320, 288, dir / "whole.mkv"));
  const auto cut = dir / "cut.mkv";
  {
    std::ofstream out(cut, std::ios::binary);
    out.write(whole.data(), static_cast<std::streamsize>(whole.size() * 6 / 10));
  }
  auto source = open_source(cut);
  ASSERT_TRUE(source) << source.error();
  std::vector<std::string> errors;
  const auto out = read_all(**source, errors);
  ASSERT_GE(out.size(), 2u);
  ASSERT_LT(out.size(), in.size());
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_TRUE(out[i].depth == in[i].depth) << i;
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find(cut.string()), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("truncated"), std::string::npos) << errors[0];
}

TEST(AzureMkv, AFileCutInsideItsHeaderIsNotReadable) {
  const auto dir = test::scratch_dir("mkv");
  const std::string whole = bytes_of(write_mkv(frames(320, 288, 1, 0.0), 320, 288, dir / "w.mkv"));
  for (std::size_t n : {std::size_t{0}, std::size_t{20}, std::size_t{300}}) {
    auto source = open_mkv_bytes(whole.substr(0, n), "cut.mkv");
    ASSERT_FALSE(source) << n;
    EXPECT_EQ(source.error().rfind("cut.mkv: ", 0), 0u) << source.error();
  }
}

TEST(AzureMkv, NotMatroskaAndMissingFilesAreNamed) {
  const auto dir = test::scratch_dir("mkv");
  { std::ofstream(dir / "text.mkv") << "this is no Matroska file\n"; }
  auto text = open_source(dir / "text.mkv");
  ASSERT_FALSE(text);
  EXPECT_NE(text.error().find("text.mkv: not a readable Matroska file"), std::string::npos)
      << text.error();
  auto missing = open_mkv(dir / "missing.mkv");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("missing.mkv: no such file"), std::string::npos);
}

TEST(AzureMkv, TheWriterRefusesWhatTheFormatCannotHold) {
  const auto dir = test::scratch_dir("mkv");
  VectorSource odd(azure_info(100, 80), frames(100, 80, 1, 0.0));
  auto a = write_azure_mkv(odd, dir / "odd.mkv");
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().find("100x80 depth image is no Azure Kinect depth mode"), std::string::npos)
      << a.error();
  SourceInfo quarter = azure_info(320, 288);
  quarter.rig.depth_unit_mm = 0.25;
  VectorSource q(quarter, frames(320, 288, 1, 0.0));
  auto b = write_azure_mkv(q, dir / "quarter.mkv");
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().find("depth unit"), std::string::npos) << b.error();
  EXPECT_FALSE(std::filesystem::exists(dir / "odd.mkv"));
}

}  // namespace
}  // namespace tofnav::sensor
