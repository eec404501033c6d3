// open_mkv(): Azure Kinect / Femto recordings through libavformat (mkv_source.hpp).

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <optional>

#include "sensor/azure_kinect.hpp"
#include "sensor/file_util.hpp"
#include "sensor/mkv_input.hpp"
#include "sensor/mkv_source.hpp"

namespace tofnav::sensor {
namespace {

using detail::AzureMkvLayout;
using detail::MkvInput;
using detail::PacketPtr;

/// One block of the DEPTH or IR track, its timestamp in ms.
struct Block {
  PacketPtr packet;
  double t_ms = 0.0;
};

std::string ms_text(double t_ms) {
  char text[48];
  std::snprintf(text, sizeof text, "%.3f ms", t_ms);
  return text;
}

/// b16g (big-endian) block -> image; the problem when its size is not width x height x 2.
Result<Image16> decode_b16g(const Block& b, int width, int height, const char* track) {
  const auto expected = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 2;
  const auto size = static_cast<std::size_t>(b.packet->size);
  if (size != expected) {
    return fail(std::string(track) + " block at " + ms_text(b.t_ms) + " is " +
                std::to_string(size) + " bytes, a " + std::to_string(width) + "x" +
                std::to_string(height) + " b16g image is " + std::to_string(expected));
  }
  Image16 image(width, height);
  const std::uint8_t* p = b.packet->data;
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]);
  return image;
}

class MkvSource final : public FrameSource {
 public:
  MkvSource(std::unique_ptr<MkvInput> input, AzureMkvLayout layout, SourceInfo info)
      : input_(std::move(input)), layout_(std::move(layout)), info_(std::move(info)) {}

  const SourceInfo& info() const override { return info_; }
  std::optional<Result<Frame>> next() override;

 private:
  /// The next DEPTH or IR block; nullopt at the end; an Error for a read failure.
  std::optional<Result<Block>> read_block(int& stream);
  Result<Frame> make_frame(Block depth, std::optional<Block> ir);
  /// The held depth block as a frame, with the held IR block when it has the same timestamp.
  Result<Frame> take_held();
  std::string place() const { return input_->name() + ": frame " + std::to_string(count_); }

  std::unique_ptr<MkvInput> input_;
  AzureMkvLayout layout_;
  SourceInfo info_;
  std::optional<Block> depth_, ir_;  ///< read, not yet given out
  std::optional<Error> error_;       ///< a read error, given out after the held frame
  int count_ = 0;                    ///< depth blocks given out
  bool finished_ = false;
};

std::optional<Result<Block>> MkvSource::read_block(int& stream) {
  AVFormatContext* fmt = input_->format();
  for (;;) {
    PacketPtr packet = detail::new_packet();
    const int rc = av_read_frame(fmt, packet.get());
    if (rc == AVERROR_EOF) return std::nullopt;
    if (rc < 0) {
      return Result<Block>(
          fail(place() + ": " + detail::av_error_text(rc) + " (the file is truncated or damaged)"));
    }
    stream = packet->stream_index;
    if (stream != layout_.depth_stream && stream != layout_.ir_stream) continue;
    const AVRational tb = fmt->streams[stream]->time_base;
    if (packet->pts == AV_NOPTS_VALUE)
      return Result<Block>(fail(place() + ": a block without a timestamp"));
    Block b;
    b.t_ms = static_cast<double>(packet->pts) * 1000.0 * tb.num / tb.den;
    b.packet = std::move(packet);
    return Result<Block>(std::move(b));
  }
}

Result<Frame> MkvSource::make_frame(Block depth, std::optional<Block> ir) {
  Frame frame;
  frame.index = count_++;
  frame.t_ms = depth.t_ms;
  auto d = decode_b16g(depth, layout_.width, layout_.height, "DEPTH");
  if (!d) return fail(input_->name() + ": frame " + std::to_string(frame.index) + ": " + d.error());
  frame.depth = std::move(*d);
  if (ir) {
    auto a = decode_b16g(*ir, layout_.width, layout_.height, "IR");
    if (!a)
      return fail(input_->name() + ": frame " + std::to_string(frame.index) + ": " + a.error());
    frame.amplitude = std::move(*a);
  }
  return frame;
}

Result<Frame> MkvSource::take_held() {
  Block d = std::move(*depth_);
  depth_.reset();
  std::optional<Block> ir;
  if (ir_ && ir_->t_ms == d.t_ms) {
    ir = std::move(ir_);
    ir_.reset();
  }
  return make_frame(std::move(d), std::move(ir));
}

// Blocks come in timestamp order; the DEPTH and IR blocks of a capture share a timestamp, in
// either order. A depth block is given out once its IR block is read, or once a later block
// shows it has none.
std::optional<Result<Frame>> MkvSource::next() {
  while (!finished_) {
    int stream = -1;
    auto block = read_block(stream);
    if (!block) break;
    if (!*block) {  // the frame held first, then the error, then the end
      finished_ = true;
      error_ = block->take_error();
      break;
    }
    Block b = std::move(block->value());
    const bool is_depth = stream == layout_.depth_stream;
    if (depth_ && (is_depth || b.t_ms > depth_->t_ms)) {
      auto frame = take_held();
      (is_depth ? depth_ : ir_) = std::move(b);
      return frame;
    }
    (is_depth ? depth_ : ir_) = std::move(b);
    if (depth_ && ((ir_ && ir_->t_ms == depth_->t_ms) || layout_.ir_stream < 0)) return take_held();
  }
  if (!finished_ && !input_->truncation().empty())
    error_ = Error{input_->name() + ": after frame " +
                   std::to_string(count_ - 1 + (depth_ ? 1 : 0)) + ": " + input_->truncation()};
  finished_ = true;
  if (depth_) return take_held();
  if (error_) {
    Error e = std::move(*error_);
    error_.reset();
    return Result<Frame>(std::move(e));
  }
  return std::nullopt;
}

std::string figures(double rms, double max) {
  char text[96];
  std::snprintf(text, sizeof text, "RMS %.3f px, max %.3f px", rms, max);
  return text;
}

Result<std::unique_ptr<FrameSource>> open_input(std::unique_ptr<MkvInput> input) {
  auto layout = detail::read_azure_layout(*input);
  if (!layout) return layout.take_error();
  const std::string origin = input->name() + ": attachment calibration.json";
  auto raw = parse_azure_depth_intrinsics(layout->calibration, origin);
  if (!raw) return raw.take_error();
  auto fit = fit_azure_depth_camera(*raw, layout->width, layout->height);
  if (!fit) return fail(origin + ": " + fit.error());
  SourceInfo info;
  info.rig.depth = fit->camera;
  info.rig.depth_unit_mm = 1.0;
  info.description =
      "Azure Kinect recording " + input->name() + " (DEPTH " + layout->depth_mode +
      (layout->ir_stream >= 0 ? ", IR" : ", no IR") + "; depth camera from calibration.json, " +
      (raw->rational() ? "rational 6KT" : "Brown-Conrady") +
      " lens model fitted by Brown-Conrady k1 k2 p1 p2 k3: " + figures(fit->rms_px, fit->max_px) +
      ")";
  const auto* cal = reinterpret_cast<const std::uint8_t*>(layout->calibration.data());
  info.content_id = hex64(fnv1a64({cal, layout->calibration.size()}));
  return std::unique_ptr<FrameSource>(
      std::make_unique<MkvSource>(std::move(input), std::move(*layout), std::move(info)));
}

}  // namespace

bool is_mkv_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".mkv";
}

Result<std::unique_ptr<FrameSource>> open_mkv(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return fail(file.string() + ": no such file");
  if (!std::filesystem::is_regular_file(file, ec)) return fail(file.string() + ": not a file");
  auto input = MkvInput::open_file(file.string());
  if (!input) return input.take_error();
  return open_input(std::move(*input));
}

Result<std::unique_ptr<FrameSource>> open_mkv_bytes(std::string bytes, const std::string& name) {
  auto input = MkvInput::open_bytes(std::move(bytes), name);
  if (!input) return input.take_error();
  return open_input(std::move(*input));
}

}  // namespace tofnav::sensor
