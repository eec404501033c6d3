// write_azure_mkv(): a FrameSource as an Azure Kinect recording, through libavformat's Matroska
// muxer (mkv_source.hpp, azure_mkv_layout.hpp).

#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>

#include "sensor/azure_mkv_layout.hpp"
#include "sensor/file_util.hpp"
#include "sensor/mkv_libav.hpp"
#include "sensor/mkv_source.hpp"

namespace tofnav::sensor {
namespace {

namespace fs = std::filesystem;
using detail::av_error_text;

/// The muxer, its file and streams; closes (and on failure removes) the file.
class MkvOutput {
 public:
  explicit MkvOutput(fs::path path) : path_(std::move(path)) {}
  ~MkvOutput() {
    if (fmt_ && fmt_->pb) avio_closep(&fmt_->pb);
    avformat_free_context(fmt_);
    std::error_code ec;
    if (!done_) fs::remove(path_, ec);
  }
  MkvOutput(const MkvOutput&) = delete;
  MkvOutput& operator=(const MkvOutput&) = delete;

  Status create();
  Status add_video(const char* title, const char* tag, const std::string& mode, int w, int h);
  Status add_attachment(const std::string& bytes);
  Status start();
  Status write(int stream, const Image16& image, double t_ms, double& rounding_ms);
  Status finish();

 private:
  std::string named(const std::string& problem) const { return path_.string() + ": " + problem; }

  fs::path path_;
  AVFormatContext* fmt_ = nullptr;
  bool done_ = false;
};

Status MkvOutput::create() {
  detail::quiet_libav();
  if (int rc = avformat_alloc_output_context2(&fmt_, nullptr, "matroska", path_.c_str()); rc < 0)
    return fail(named("cannot create a Matroska muxer (" + av_error_text(rc) + ")"));
  fmt_->flags |= AVFMT_FLAG_BITEXACT;  // same frames, same bytes
  av_dict_set(&fmt_->metadata, "title", "Azure Kinect", 0);
  av_dict_set(&fmt_->metadata, "K4A_START_OFFSET_NS", "0", 0);
  av_dict_set(&fmt_->metadata, "K4A_WIRED_SYNC_MODE", "STANDALONE", 0);
  return ok_status();
}

Status MkvOutput::add_video(const char* title, const char* tag, const std::string& mode, int w,
                            int h) {
  AVStream* st = avformat_new_stream(fmt_, nullptr);
  if (!st) return fail(named("out of memory"));
  AVCodecParameters* p = st->codecpar;
  p->codec_type = AVMEDIA_TYPE_VIDEO;
  p->codec_id = AV_CODEC_ID_RAWVIDEO;
  p->codec_tag = 0;  // raw in VFW mode; the fourcc goes in afterwards (patch_vfw_headers)
  p->bits_per_coded_sample = 16;
  p->width = w;
  p->height = h;
  st->time_base = AVRational{1, 1000};
  av_dict_set(&st->metadata, "title", title, 0);
  av_dict_set(&st->metadata, tag, mode.c_str(), 0);
  return ok_status();
}

Status MkvOutput::add_attachment(const std::string& bytes) {
  AVStream* st = avformat_new_stream(fmt_, nullptr);
  if (!st) return fail(named("out of memory"));
  AVCodecParameters* p = st->codecpar;
  p->codec_type = AVMEDIA_TYPE_ATTACHMENT;
  p->codec_id = AV_CODEC_ID_NONE;
  p->extradata =
      static_cast<std::uint8_t*>(av_mallocz(bytes.size() + AV_INPUT_BUFFER_PADDING_SIZE));
  if (!p->extradata) return fail(named("out of memory"));
  std::memcpy(p->extradata, bytes.data(), bytes.size());
  p->extradata_size = static_cast<int>(bytes.size());
  av_dict_set(&st->metadata, "filename", detail::kCalibrationFile, 0);
  av_dict_set(&st->metadata, "mimetype", "application/octet-stream", 0);
  av_dict_set(&st->metadata, "K4A_CALIBRATION_FILE", detail::kCalibrationFile, 0);
  return ok_status();
}

Status MkvOutput::start() {
  if (int rc = avio_open(&fmt_->pb, path_.c_str(), AVIO_FLAG_WRITE); rc < 0)
    return fail(named("cannot open for writing (" + av_error_text(rc) + ")"));
  // Raw video goes in VFW mode (CodecID V_MS/VFW/FOURCC + BITMAPINFOHEADER), as the Azure
  // Kinect recorder writes it; libavformat wants that asked for. No CRC-32 elements, so that
  // patch_vfw_headers() may set the fourcc in the header afterwards.
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "allow_raw_vfw", "1", 0);
  av_dict_set(&opts, "write_crc32", "0", 0);
  const int rc = avformat_write_header(fmt_, &opts);
  av_dict_free(&opts);
  if (rc < 0) return fail(named("cannot write the Matroska header (" + av_error_text(rc) + ")"));
  return ok_status();
}

Status MkvOutput::write(int stream, const Image16& image, double t_ms, double& rounding_ms) {
  const AVRational tb = fmt_->streams[stream]->time_base;
  const double ticks = t_ms / 1000.0 * tb.den / tb.num;
  const auto pts = static_cast<std::int64_t>(std::llround(ticks));
  rounding_ms = std::abs(static_cast<double>(pts) - ticks) * 1000.0 * tb.num / tb.den;
  detail::PacketPtr packet = detail::new_packet();
  if (!packet || av_new_packet(packet.get(), static_cast<int>(image.size() * 2)) < 0)
    return fail(named("out of memory"));
  for (std::size_t i = 0; i < image.size(); ++i) {  // b16g: big-endian
    packet->data[2 * i] = static_cast<std::uint8_t>(image.pixels[i] >> 8);
    packet->data[2 * i + 1] = static_cast<std::uint8_t>(image.pixels[i] & 0xff);
  }
  packet->stream_index = stream;
  packet->pts = packet->dts = pts;
  packet->flags |= AV_PKT_FLAG_KEY;
  if (int rc = av_interleaved_write_frame(fmt_, packet.get()); rc < 0)
    return fail(named("cannot write the block at " + std::to_string(t_ms) + " ms (" +
                      av_error_text(rc) + ")"));
  return ok_status();
}

Status MkvOutput::finish() {
  if (int rc = av_write_trailer(fmt_); rc < 0)
    return fail(named("cannot finish the file (" + av_error_text(rc) + ")"));
  if (int rc = avio_closep(&fmt_->pb); rc < 0)
    return fail(named("cannot close (" + av_error_text(rc) + ")"));
  done_ = true;
  return ok_status();
}

/// libavformat 5.1 writes raw video in VFW mode only without a fourcc: a BITMAPINFOHEADER with
/// compression 0 (BI_RGB) and a negative (top-down) height. The vendors' header has compression
/// "b16g" and the positive height. Both are fixed-size fields of the 40-byte CodecPrivate
/// (EBML id 63 A2, size 40) of each track before the first Cluster: set in place.
Status patch_vfw_headers(const fs::path& path, int tracks) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  std::string head(std::size_t{1} << 16, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(f.gcount()));
  f.clear();
  const std::string cluster = "\x1f\x43\xb6\x75", bih = {'\x63', '\xa2', '\xa8', '\x28', 0, 0, 0};
  const std::size_t end = std::min(head.find(cluster), head.size());
  int patched = 0;
  for (std::size_t at = head.find(bih); at < end && patched < tracks; at = head.find(bih, at + 1)) {
    const std::size_t h = at + 3 + 8, compression = at + 3 + 16;  // biHeight, biCompression
    std::int32_t height = 0;
    std::memcpy(&height, head.data() + h, 4);
    height = height < 0 ? -height : height;
    f.seekp(static_cast<std::streamoff>(h));
    f.write(reinterpret_cast<const char*>(&height), 4);  // little-endian, as BITMAPINFOHEADER
    f.seekp(static_cast<std::streamoff>(compression));
    f.write(detail::kB16g, 4);
    ++patched;
  }
  f.flush();
  if (!f || patched != tracks)
    return fail(path.string() + ": could not set the b16g fourcc of " + std::to_string(tracks) +
                " track headers (found " + std::to_string(patched) + ")");
  return ok_status();
}

Status check_source(const SourceInfo& info, const std::string& mode) {
  const auto& cam = info.rig.depth;
  if (mode.empty()) {
    return fail("a " + std::to_string(cam.width) + "x" + std::to_string(cam.height) +
                " depth image is no Azure Kinect depth mode (640x576, 320x288, 1024x1024, "
                "512x512)");
  }
  if (info.rig.depth_unit_mm != 1.0) {
    return fail("depth unit is " + std::to_string(info.rig.depth_unit_mm) +
                " mm; the Azure Kinect format stores depth in mm");
  }
  return ok_status();
}

}  // namespace

Result<MkvWriteSummary> write_azure_mkv(FrameSource& source, const fs::path& out,
                                        const MkvWriteOptions& options) {
  const SourceInfo& info = source.info();
  MkvWriteSummary summary;
  summary.depth_mode = detail::azure_depth_mode(info.rig.depth.width, info.rig.depth.height);
  if (auto s = check_source(info, summary.depth_mode); !s)
    return fail(out.string() + ": " + s.error());
  std::error_code ec;
  if (fs::exists(out, ec) && !options.overwrite)
    return fail(out.string() + ": exists (overwrite not asked for)");
  std::string calibration;
  if (!options.calibration.empty()) {
    auto text = read_text_file(options.calibration, std::size_t{4} << 20);
    if (!text) return text.take_error();
    calibration = std::move(*text);
  }
  std::optional<Result<Frame>> frame = source.next();
  if (frame && !*frame) return frame->take_error();
  const bool ir = frame && !(*frame)->amplitude.empty();

  MkvOutput mkv(out);
  const int w = info.rig.depth.width, h = info.rig.depth.height;
  if (auto s = mkv.create(); !s) return s.take_error();
  if (auto s = mkv.add_video(detail::kDepthTrack, "K4A_DEPTH_MODE", summary.depth_mode, w, h); !s)
    return s.take_error();
  if (ir) {
    if (auto s = mkv.add_video(detail::kIrTrack, "K4A_IR_MODE", "ACTIVE", w, h); !s)
      return s.take_error();
  }
  if (!calibration.empty()) {
    if (auto s = mkv.add_attachment(calibration); !s) return s.take_error();
  }
  if (auto s = mkv.start(); !s) return s.take_error();
  for (; frame; frame = source.next()) {
    if (!*frame) return frame->take_error();
    const Frame& f = frame->value();
    if (f.depth.width != w || f.depth.height != h ||
        (ir && !f.amplitude.empty() && f.amplitude.size() != f.depth.size()))
      return fail(out.string() + ": frame " + std::to_string(f.index) +
                  " has images of another size than the depth camera's");
    double rounding = 0.0;
    if (auto s = mkv.write(0, f.depth, f.t_ms, rounding); !s) return s.take_error();
    summary.max_time_rounding_ms = std::max(summary.max_time_rounding_ms, rounding);
    ++summary.frames;
    if (ir && !f.amplitude.empty()) {
      if (auto s = mkv.write(1, f.amplitude, f.t_ms, rounding); !s) return s.take_error();
      ++summary.ir_frames;
    }
  }
  if (auto s = mkv.finish(); !s) return s.take_error();
  if (auto s = patch_vfw_headers(out, ir ? 2 : 1); !s) return s.take_error();
  return summary;
}

}  // namespace tofnav::sensor
