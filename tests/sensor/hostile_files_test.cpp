// Issue 21: files a hostile user (or a broken disk) puts where frames are expected. Each is a
// damaged frame or an open error naming the file; none hangs, spins or allocates without bound.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sensor/azure_kinect.hpp"
#include "sensor/image_io.hpp"
#include "sensor/recording.hpp"
#include "support/data.hpp"
#include "synthetic.hpp"

namespace tofnav::sensor {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path make_recording(const std::string& name, int frames = 3) {
  const auto dir = test::scratch_dir(name);
  const SourceInfo info = test::synthetic_info(24, 16, false);
  auto writer = RecordingWriter::create(dir, info);
  EXPECT_TRUE(writer);
  for (int i = 0; i < frames; ++i)
    EXPECT_TRUE(writer->write(test::synthetic_frame(info, i, 10.0 * i, 5)));
  EXPECT_TRUE(writer->finish());
  return dir;
}

/// Reads frame `position` and expects an error holding every one of `words`.
void expect_damaged(RecordingSource& source, int position, std::vector<std::string> words) {
  const Result<Frame> r = source.read(position);
  ASSERT_FALSE(r) << "frame " << position << " should be damaged";
  for (const auto& w : words)
    EXPECT_NE(r.error().find(w), std::string::npos) << "\"" << w << "\" not in: " << r.error();
}

/// Unblocks a reader stuck on `fifo` after a while, so that a regression fails instead of hanging
/// the test run: the reader then sees an empty file (end of file), not a refusal.
class FifoRescuer {
 public:
  explicit FifoRescuer(fs::path fifo)
      : fifo_(std::move(fifo)), thread_([this] {
          std::unique_lock lock(mutex_);
          while (!done_) {
            if (done_cv_.wait_for(lock, std::chrono::seconds(20)) == std::cv_status::timeout) {
              const int fd = ::open(fifo_.c_str(), O_WRONLY | O_NONBLOCK);
              if (fd >= 0) ::close(fd);
            }
          }
        }) {}
  ~FifoRescuer() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }

 private:
  fs::path fifo_;
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;
};

TEST(HostileFiles, ADepthFileLinkedToDevZeroIsADamagedFrameNamingIt) {
  const auto dir = make_recording("hostile");
  fs::remove(dir / "depth/000001.png");
  fs::create_symlink("/dev/zero", dir / "depth/000001.png");
  auto source = open_recording(dir);
  ASSERT_TRUE(source) << source.error();
  expect_damaged(**source, 1, {"depth/000001.png", "resolves to /dev/zero"});
  // The image reader refuses it too (a plain PNG folder may link its frames from elsewhere).
  const auto direct = read_png16(dir / "depth/000001.png");
  ASSERT_FALSE(direct);
  EXPECT_NE(direct.error().find("not a regular file"), std::string::npos) << direct.error();
  EXPECT_TRUE((*source)->read(0).ok());
  EXPECT_TRUE((*source)->read(2).ok());
}

TEST(HostileFiles, ADepthFileThatIsAFifoIsRefusedWithoutWaitingForAWriter) {
  const auto dir = make_recording("hostile");
  const fs::path fifo = dir / "depth/000002.png";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const FifoRescuer rescuer(fifo);
  auto source = open_recording(dir);
  ASSERT_TRUE(source) << source.error();
  expect_damaged(**source, 2, {"depth/000002.png", "not a regular file"});
}

TEST(HostileFiles, ADepthFileFarLargerThanItsFrameCanBeIsRefusedBeforeReading) {
  const auto dir = make_recording("hostile");
  auto bytes = test::file_bytes(dir / "depth/000000.png");
  bytes.resize(bytes.size() + (8u << 20), 0);  // a valid PNG followed by 8 MiB
  test::put_bytes(dir / "depth/000000.png", bytes);
  auto source = open_recording(dir);
  ASSERT_TRUE(source) << source.error();
  expect_damaged(**source, 0, {"depth/000000.png", "larger than a 24x16 frame can be"});
  EXPECT_TRUE((*source)->read(1).ok());
}

std::vector<std::uint8_t> chunk(const char* type, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> out;
  const auto n = static_cast<std::uint32_t>(data.size());
  for (int s : {24, 16, 8, 0}) out.push_back(static_cast<std::uint8_t>(n >> s));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  out.insert(out.end(), body.begin(), body.end());
  const auto crc =
      static_cast<std::uint32_t>(crc32(0, body.data(), static_cast<uInt>(body.size())));
  for (int s : {24, 16, 8, 0}) out.push_back(static_cast<std::uint8_t>(crc >> s));
  return out;
}

/// A PNG of about 100 bytes whose header claims `w` x `h` 16-bit grey pixels.
std::vector<std::uint8_t> lying_png(std::uint32_t w, std::uint32_t h) {
  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  for (std::uint32_t v : {w, h})
    for (int s : {24, 16, 8, 0}) ihdr.push_back(static_cast<std::uint8_t>(v >> s));
  for (std::uint8_t b : {16, 0, 0, 0, 0}) ihdr.push_back(b);  // 16-bit grey, no interlace
  for (const auto& c :
       {chunk("IHDR", ihdr), chunk("IDAT", std::vector<std::uint8_t>(40, 0x5a)), chunk("IEND", {})})
    png.insert(png.end(), c.begin(), c.end());
  return png;
}

TEST(HostileFiles, APngFolderWhoseSmallFileClaimsAHugeFrameIsRefusedBeforeTheLensFit) {
  const auto dir = test::scratch_dir("hostile-azure");
  json calib = json::parse(
      test::file_text(test::data_file("azure-kinect-depth-ir-frames/TestCalibration.json")));
  for (json& cam : calib["CalibrationInformation"]["Cameras"]) {
    cam["SensorWidth"] = 16384;
    cam["SensorHeight"] = 16384;
  }
  test::put_text(dir / "calibration.json", calib.dump());
  const auto png = lying_png(16384, 16384);
  ASSERT_LT(png.size(), 120u);
  test::put_bytes(dir / "000000-depth.png", png);
  const auto source = open_png_folder(dir);
  ASSERT_FALSE(source);
  EXPECT_NE(source.error().find("000000-depth.png"), std::string::npos) << source.error();
  EXPECT_NE(source.error().find("16384x16384"), std::string::npos) << source.error();
  EXPECT_NE(source.error().find("more than a " + std::to_string(png.size()) + "-byte file"),
            std::string::npos)
      << source.error();
}

// --resume identifies the recording by its content: the same bytes in another folder are the
// same recording; another first frame (or another recording.json) is not.
TEST(HostileFiles, ARecordingIsIdentifiedByItsContentNotItsPath) {
  const auto a = make_recording("content-a");
  const auto moved = test::scratch_dir("content-moved");
  fs::remove_all(moved);
  fs::copy(a, moved, fs::copy_options::recursive);
  const auto b = make_recording("content-b");
  {
    auto bytes = test::file_bytes(b / "depth/000000.png");  // same size, one pixel changed
    Image16 depth = *decode_png16(bytes, "d");
    depth(3, 3) ^= 1;
    ASSERT_TRUE(write_png16(b / "depth/000000.png", depth));
  }
  const auto id = [](const fs::path& dir) {
    auto s = open_recording(dir);
    EXPECT_TRUE(s) << s.error();
    return s ? (*s)->info().content_id : std::string();
  };
  EXPECT_EQ(id(a).size(), 16u);
  EXPECT_EQ(id(a), id(moved));
  EXPECT_NE(id(a), id(b));
}

// Issue 21: a symlink in a recording folder was followed wherever it led.
TEST(HostileFiles, AFrameFileLinkedOutsideTheRecordingIsADamagedFrame) {
  const auto dir = make_recording("hostile");
  const auto outside = test::scratch_dir("hostile-outside");
  fs::copy_file(dir / "depth/000001.png", outside / "secret.png");
  fs::remove(dir / "depth/000001.png");
  fs::create_symlink(outside / "secret.png", dir / "depth/000001.png");
  // A link that stays inside the folder is fine.
  fs::rename(dir / "depth/000002.png", dir / "depth/moved.png");
  fs::create_symlink("moved.png", dir / "depth/000002.png");
  auto source = open_recording(dir);
  ASSERT_TRUE(source) << source.error();
  expect_damaged(**source, 1, {"depth/000001.png", "outside the recording folder"});
  EXPECT_TRUE((*source)->read(2).ok()) << (*source)->read(2).error();
  // The recording folder itself may be reached through a link.
  const auto link = test::scratch_dir("hostile-link");
  fs::remove_all(link);
  fs::create_directory_symlink(dir, link);
  auto linked = open_recording(link);
  ASSERT_TRUE(linked) << linked.error();
  EXPECT_TRUE((*linked)->read(0).ok()) << (*linked)->read(0).error();
  expect_damaged(**linked, 1, {"outside the recording folder"});
}

TEST(HostileFiles, AModelLinkedOutsideTheRecordingIsDroppedWithAProblem) {
  const auto dir = make_recording("hostile");
  const auto outside = test::scratch_dir("hostile-outside");
  test::put_text(outside / "secret.stl", "solid x\nendsolid x\n");
  fs::create_directories(dir / "models");
  fs::create_symlink(outside / "secret.stl", dir / "models/impactor.stl");
  json j = json::parse(test::file_text(dir / "recording.json"));
  j["models"] = {{"impactor", "models/impactor.stl"}};
  test::put_text(dir / "recording.json", j.dump(1));
  auto source = open_recording(dir);
  ASSERT_TRUE(source) << source.error();
  EXPECT_EQ((*source)->info().models.count("impactor"), 0u);
  std::string problems;
  for (const auto& p : (*source)->problems()) problems += p + "\n";
  EXPECT_NE(problems.find("models/impactor.stl: resolves to"), std::string::npos) << problems;
  EXPECT_NE(problems.find("outside the recording folder"), std::string::npos) << problems;
}

}  // namespace
}  // namespace tofnav::sensor
