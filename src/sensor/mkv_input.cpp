#include "sensor/mkv_input.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "sensor/azure_mkv_layout.hpp"

namespace tofnav::sensor::detail {
namespace {

std::string metadata(const AVDictionary* dict, const char* key) {
  const AVDictionaryEntry* e = av_dict_get(dict, key, nullptr, 0);
  return e ? e->value : "";
}

std::string fourcc_text(std::uint32_t tag) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((tag >> (8 * i)) & 0xff);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

int find_track(const AVFormatContext* fmt, const char* name) {
  for (unsigned i = 0; i < fmt->nb_streams; ++i) {
    const AVStream* st = fmt->streams[i];
    if (st->codecpar->codec_type == AVMEDIA_TYPE_VIDEO && metadata(st->metadata, "title") == name)
      return static_cast<int>(i);
  }
  return -1;
}

/// A b16g track of `width` x `height` (0 x 0: any size), or the problem.
std::string b16g_problem(const AVStream* st, const char* track, int width, int height) {
  const AVCodecParameters* p = st->codecpar;
  std::uint32_t b16g = 0;
  std::memcpy(&b16g, kB16g, 4);
  if (p->codec_tag != b16g) {  // VFW or V_UNCOMPRESSED; libavformat may name no codec for it
    return std::string(track) + " track has codec " + avcodec_get_name(p->codec_id) + " (" +
           fourcc_text(p->codec_tag) + "), expected raw b16g (16-bit big-endian grey)";
  }
  if (p->width <= 0 || p->height <= 0 || p->width > 8192 || p->height > 8192)
    return std::string(track) + " track has no usable image size";
  if (width > 0 && (p->width != width || p->height != height)) {
    return std::string(track) + " track is " + std::to_string(p->width) + "x" +
           std::to_string(p->height) + ", DEPTH is " + std::to_string(width) + "x" +
           std::to_string(height);
  }
  return "";
}

std::string calibration_attachment(const AVFormatContext* fmt) {
  for (unsigned i = 0; i < fmt->nb_streams; ++i) {
    const AVStream* st = fmt->streams[i];
    if (st->codecpar->codec_type != AVMEDIA_TYPE_ATTACHMENT) continue;
    if (metadata(st->metadata, "filename") != kCalibrationFile &&
        metadata(st->metadata, "K4A_CALIBRATION_FILE").empty())
      continue;
    const AVCodecParameters* p = st->codecpar;
    if (p->extradata && p->extradata_size > 0)
      return {reinterpret_cast<const char*>(p->extradata),
              static_cast<std::size_t>(p->extradata_size)};
  }
  return "";
}

/// An EBML variable-length integer at `at` (RFC 8794 section 4): its value without the length
/// marker (or with it, for element ids), its length; 0 length when it does not fit.
struct Vint {
  std::uint64_t value = 0;
  std::size_t length = 0;
  bool unknown = false;  ///< all value bits set: "unknown size"
};

Vint read_vint(std::string_view b, std::size_t at, bool keep_marker) {
  Vint v;
  if (at >= b.size()) return v;
  const auto first = static_cast<std::uint8_t>(b[at]);
  std::size_t length = 1;
  while (length <= 8 && !(first & (0x80 >> (length - 1)))) ++length;
  if (length > 8 || at + length > b.size()) return v;
  std::uint64_t value = keep_marker ? first : (first & (0xffu >> length));
  bool all_ones = value == (0xffu >> length);
  for (std::size_t i = 1; i < length; ++i) {
    const auto byte = static_cast<std::uint8_t>(b[at + i]);
    value = (value << 8) | byte;
    all_ones = all_ones && byte == 0xff;
  }
  v.value = value;
  v.length = length;
  v.unknown = !keep_marker && all_ones;
  return v;
}

}  // namespace

std::string segment_truncation(std::string_view head, std::uint64_t file_size) {
  constexpr std::uint64_t kEbml = 0x1A45DFA3, kSegment = 0x18538067;
  const Vint ebml = read_vint(head, 0, true);
  if (ebml.length == 0 || ebml.value != kEbml) return "";
  const Vint ebml_size = read_vint(head, ebml.length, false);
  if (ebml_size.length == 0 || ebml_size.unknown) return "";
  const std::uint64_t at = ebml.length + ebml_size.length + ebml_size.value;
  if (at >= head.size()) return "";
  const Vint segment = read_vint(head, at, true);
  if (segment.length == 0 || segment.value != kSegment) return "";
  const Vint size = read_vint(head, at + segment.length, false);
  if (size.length == 0 || size.unknown) return "";
  const std::uint64_t end = at + segment.length + size.length + size.value;
  if (end <= file_size) return "";
  return "truncated: its Segment declares " + std::to_string(end) + " bytes, the file has " +
         std::to_string(file_size);
}

MkvInput::~MkvInput() {
  avformat_close_input(&fmt_);
  if (io_) {
    av_freep(&io_->buffer);
    avio_context_free(&io_);
  }
}

Result<std::unique_ptr<MkvInput>> MkvInput::open_file(const std::string& path) {
  quiet_libav();
  std::unique_ptr<MkvInput> in(new MkvInput);
  in->name_ = path;
  const AVInputFormat* matroska = av_find_input_format("matroska");
  if (int rc = avformat_open_input(&in->fmt_, path.c_str(), matroska, nullptr); rc < 0)
    return fail(path + ": not a readable Matroska file (" + av_error_text(rc) + ")");
  std::string head(256, '\0');
  std::ifstream file(path, std::ios::binary);
  file.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(file.gcount()));
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) in->truncation_ = segment_truncation(head, size);
  return in;
}

int MkvInput::read(void* opaque, std::uint8_t* buf, int size) {
  auto* in = static_cast<MkvInput*>(opaque);
  const std::size_t left = in->bytes_.size() - std::min(in->pos_, in->bytes_.size());
  const std::size_t n = std::min(left, static_cast<std::size_t>(std::max(size, 0)));
  if (n == 0) return AVERROR_EOF;
  std::memcpy(buf, in->bytes_.data() + in->pos_, n);
  in->pos_ += n;
  return static_cast<int>(n);
}

std::int64_t MkvInput::seek(void* opaque, std::int64_t offset, int whence) {
  auto* in = static_cast<MkvInput*>(opaque);
  const auto size = static_cast<std::int64_t>(in->bytes_.size());
  std::int64_t to = offset;
  switch (whence & ~AVSEEK_FORCE) {
    case AVSEEK_SIZE:
      return size;
    case SEEK_SET:
      break;
    case SEEK_CUR:
      to = static_cast<std::int64_t>(in->pos_) + offset;
      break;
    case SEEK_END:
      to = size + offset;
      break;
    default:
      return -1;
  }
  if (to < 0 || to > size) return -1;
  in->pos_ = static_cast<std::size_t>(to);
  return to;
}

Result<std::unique_ptr<MkvInput>> MkvInput::open_bytes(std::string bytes, const std::string& name) {
  quiet_libav();
  std::unique_ptr<MkvInput> in(new MkvInput);
  in->name_ = name;
  in->bytes_ = std::move(bytes);
  constexpr int kBuffer = 1 << 16;
  auto* buffer = static_cast<unsigned char*>(av_malloc(kBuffer));
  in->io_ =
      avio_alloc_context(buffer, kBuffer, 0, in.get(), &MkvInput::read, nullptr, &MkvInput::seek);
  in->fmt_ = avformat_alloc_context();
  if (!buffer || !in->io_ || !in->fmt_) return fail(name + ": out of memory");
  in->fmt_->pb = in->io_;
  const AVInputFormat* matroska = av_find_input_format("matroska");
  if (int rc = avformat_open_input(&in->fmt_, nullptr, matroska, nullptr); rc < 0)
    return fail(name + ": not a readable Matroska file (" + av_error_text(rc) + ")");
  in->truncation_ = segment_truncation(in->bytes_, in->bytes_.size());
  return in;
}

Result<AzureMkvLayout> read_azure_layout(const MkvInput& input) {
  const AVFormatContext* fmt = input.format();
  const std::string& name = input.name();
  AzureMkvLayout out;
  out.depth_stream = find_track(fmt, kDepthTrack);
  if (out.depth_stream < 0) {
    return fail(name +
                ": no DEPTH track (not an Azure Kinect / Femto recording, or one recorded with "
                "depth mode OFF or PASSIVE_IR)");
  }
  const AVStream* depth = fmt->streams[out.depth_stream];
  if (auto why = b16g_problem(depth, kDepthTrack, 0, 0); !why.empty())
    return fail(name + ": " + why);
  out.width = depth->codecpar->width;
  out.height = depth->codecpar->height;
  const std::string by_size = azure_depth_mode(out.width, out.height);
  out.depth_mode = metadata(depth->metadata, "K4A_DEPTH_MODE");
  if (by_size.empty() || (!out.depth_mode.empty() && out.depth_mode != by_size)) {
    return fail(name + ": DEPTH track is " + std::to_string(out.width) + "x" +
                std::to_string(out.height) +
                (out.depth_mode.empty() ? "" : ", tagged K4A_DEPTH_MODE " + out.depth_mode) +
                ": not an Azure Kinect depth mode (640x576, 320x288, 1024x1024, 512x512)");
  }
  out.depth_mode = by_size;
  out.ir_stream = find_track(fmt, kIrTrack);
  if (out.ir_stream >= 0) {
    if (auto why = b16g_problem(fmt->streams[out.ir_stream], kIrTrack, out.width, out.height);
        !why.empty())
      return fail(name + ": " + why);
  }
  out.calibration = calibration_attachment(fmt);
  if (out.calibration.empty()) {
    return fail(name +
                ": no calibration.json attachment (the Azure Kinect / Femto recorders attach the "
                "device calibration; without it the depth camera is unknown)");
  }
  return out;
}

}  // namespace tofnav::sensor::detail
