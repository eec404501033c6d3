// OpenNI2 sources against Debian's DummyDevice driver (URI "Dummy": 320x240 DEPTH_1_MM frames
// every 33 ms, no IR sensor, no fields of view) and its file driver (OniFile).

#include <gtest/gtest.h>

#include <openni2/OpenNI.h>
#include <cmath>

#include "sensor/openni2_source.hpp"
#include "sensor/recording.hpp"
#include "support/data.hpp"

namespace tofnav::sensor {
namespace {

TEST(OpenNi2, NoDeviceConnectedIsSaidPlainly) {
  auto devices = list_openni2_devices();
  ASSERT_TRUE(devices) << devices.error();
  ASSERT_TRUE(devices->empty()) << "this test expects a machine without depth cameras";
  auto source = open_source("openni2://");
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().find("openni2://: no OpenNI2 device connected"), std::string::npos)
      << source.error();
}

TEST(OpenNi2, TheDummyDeviceGivesDepthFramesWithTimestamps) {
  auto source = open_source("openni2://Dummy");
  ASSERT_TRUE(source) << source.error();
  const SourceInfo& info = (*source)->info();
  EXPECT_EQ(info.rig.depth.width, 320);
  EXPECT_EQ(info.rig.depth.height, 240);
  EXPECT_EQ(info.rig.depth_unit_mm, 1.0);
  EXPECT_EQ(info.rig.depth.fx, 0.0) << "DummyDevice reports no field of view";
  EXPECT_NE(info.description.find("give --calibration"), std::string::npos) << info.description;
  double previous_ms = 0.0;
  for (int i = 0; i < 4; ++i) {
    auto f = (*source)->next();
    ASSERT_TRUE(f && *f) << (f ? f->error() : "end");
    EXPECT_EQ((*f)->index, i);
    // The driver stamps frame n at n x 33000 us; a loaded machine may skip frames.
    const double steps = (*f)->t_ms / 33.0;
    EXPECT_EQ(steps, std::round(steps)) << (*f)->t_ms;
    EXPECT_TRUE(i == 0 ? (*f)->t_ms == 0.0 : (*f)->t_ms > previous_ms) << (*f)->t_ms;
    previous_ms = (*f)->t_ms;
    EXPECT_EQ((*f)->depth.width, 320);
    EXPECT_EQ((*f)->depth.height, 240);
    EXPECT_TRUE((*f)->amplitude.empty());
  }
}

TEST(OpenNi2, ABadUriAndAMissingFileAreNamed) {
  auto bad = open_source("openni2://no-such-device");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("openni2://no-such-device: no OpenNI2 device or file there"),
            std::string::npos)
      << bad.error();
  const auto missing = (test::scratch_dir("oni") / "missing.oni").string();
  for (const std::string& uri : {"openni2://" + missing, missing}) {
    auto m = open_source(uri);
    ASSERT_FALSE(m);
    EXPECT_NE(m.error().find(uri + ": no such .oni file"), std::string::npos) << m.error();
  }
}

/// Records `frames` depth frames of the DummyDevice with openni::Recorder; their pixels.
std::vector<std::vector<std::uint16_t>> record_dummy(const std::string& file, int frames) {
  openni::Device device;
  EXPECT_EQ(device.open("Dummy"), openni::STATUS_OK) << openni::OpenNI::getExtendedError();
  openni::VideoStream depth;
  EXPECT_EQ(depth.create(device, openni::SENSOR_DEPTH), openni::STATUS_OK);
  openni::Recorder recorder;
  EXPECT_EQ(recorder.create(file.c_str()), openni::STATUS_OK);
  EXPECT_EQ(recorder.attach(depth), openni::STATUS_OK);
  EXPECT_EQ(depth.start(), openni::STATUS_OK);
  EXPECT_EQ(recorder.start(), openni::STATUS_OK);
  std::vector<std::vector<std::uint16_t>> out;
  for (int i = 0; i < frames; ++i) {
    openni::VideoFrameRef f;
    EXPECT_EQ(depth.readFrame(&f), openni::STATUS_OK);
    const auto* p = static_cast<const std::uint16_t*>(f.getData());
    out.emplace_back(p, p + f.getWidth() * f.getHeight());
  }
  recorder.stop();
  recorder.destroy();
  depth.stop();
  depth.destroy();
  device.close();
  return out;
}

// Known broken: with Debian's OpenNI2 2.2.0.33, a file recorded here from the DummyDevice
// (openni::Recorder, 6 frames; PlaybackControl counts them) never delivers a frame on replay:
// waitForAnyStream times out and readFrame / PlaybackControl::seek block, at every playback
// speed. Disabled until the cause (the OniFile driver or the recording) is found.
TEST(OpenNi2, DISABLED_AnOniFileRecordedFromTheDummyDeviceIsReplayed) {
  ASSERT_TRUE(list_openni2_devices());  // starts OpenNI2
  const auto file = (test::scratch_dir("oni") / "dummy.oni").string();
  const auto recorded = record_dummy(file, 6);
  auto source = open_source(file);
  ASSERT_TRUE(source) << source.error();
  ASSERT_TRUE((*source)->info().frame_count);
  const int n = *(*source)->info().frame_count;
  EXPECT_GE(n, 1);
  int read = 0;
  while (auto f = (*source)->next()) {
    ASSERT_TRUE(*f) << f->error();
    ++read;
  }
  EXPECT_EQ(read, n);
}

}  // namespace
}  // namespace tofnav::sensor
