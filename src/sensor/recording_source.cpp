#include <algorithm>
#include <string>

#include "sensor/image_io.hpp"
#include "sensor/recording.hpp"
#include "sensor/recording_index.hpp"

namespace tofnav::sensor {
namespace detail {
namespace {

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

template <class Pixel>
Status check_size(const Image<Pixel>& image, const std::filesystem::path& file, int w, int h,
                  const char* camera) {
  if (image.width == w && image.height == h) return ok_status();
  return fail(file.string() + ": image is " + size_text(image.width, image.height) + ", " + camera +
              " is " + size_text(w, h));
}

Status check_mask_ids(const Image8& mask, const std::filesystem::path& file,
                      const std::map<int, std::string>& ids) {
  bool known[256] = {};
  known[0] = true;
  for (const auto& [id, name] : ids)
    if (id >= 0 && id < 256) known[id] = true;
  for (int y = 0; y < mask.height; ++y) {
    const std::uint8_t* row = mask.row(y);
    for (int x = 0; x < mask.width; ++x) {
      if (!known[row[x]]) {
        return fail(file.string() + ": pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                    ") has id " + std::to_string(row[x]) + ", not listed in mask_ids");
      }
    }
  }
  return ok_status();
}

}  // namespace

Status check_inside(const RecordingIndex& index, const std::filesystem::path& file) {
  if (index.contained_in.empty() || file.empty()) return ok_status();
  std::error_code ec;
  const std::filesystem::path real = std::filesystem::canonical(file, ec);
  if (ec) return ok_status();  // missing: the read says so
  const auto [end, rest] =
      std::mismatch(index.contained_in.begin(), index.contained_in.end(), real.begin(), real.end());
  if (end == index.contained_in.end()) return ok_status();
  return fail(file.string() + ": resolves to " + real.string() +
              ", outside the recording folder (links may not leave it)");
}

Result<Frame> read_frame(const RecordingIndex& index, const FrameEntry& entry) {
  if (!entry.problem.empty()) return fail(entry.problem);
  for (const auto* file : {&entry.depth, &entry.amplitude, &entry.color, &entry.mask})
    if (Status s = check_inside(index, *file); !s) return s.take_error();
  const camera::Rig& rig = index.info.rig;
  Frame frame;
  frame.index = entry.index;
  frame.t_ms = entry.t_ms;

  const int w = rig.depth.width, h = rig.depth.height;
  auto depth = read_png16(entry.depth, frame_read_limit(w, h, 2));
  if (!depth) return depth.take_error();
  if (auto s = check_size(*depth, entry.depth, rig.depth.width, rig.depth.height, "depth_camera");
      !s)
    return s.take_error();
  frame.depth = std::move(*depth);

  if (!entry.amplitude.empty()) {
    auto amplitude = read_png16(entry.amplitude, frame_read_limit(w, h, 2));
    if (!amplitude) return amplitude.take_error();
    if (auto s = check_size(*amplitude, entry.amplitude, rig.depth.width, rig.depth.height,
                            "depth_camera");
        !s)
      return s.take_error();
    frame.amplitude = std::move(*amplitude);
  }

  if (!entry.color.empty()) {
    if (!rig.has_color())
      return fail(entry.color.string() + ": colour image, but the recording has no color_camera");
    auto color = read_rgb(entry.color, frame_read_limit(rig.color.width, rig.color.height, 3));
    if (!color) return color.take_error();
    if (auto s = check_size(*color, entry.color, rig.color.width, rig.color.height, "color_camera");
        !s)
      return s.take_error();
    frame.color = std::move(*color);
  }

  if (entry.objects || !entry.mask.empty()) {
    FrameTruth truth;
    if (entry.objects) truth.objects = *entry.objects;
    if (!entry.mask.empty()) {
      auto mask = read_png8(entry.mask, frame_read_limit(w, h, 1));
      if (!mask) return mask.take_error();
      if (auto s = check_size(*mask, entry.mask, rig.depth.width, rig.depth.height, "depth_camera");
          !s)
        return s.take_error();
      if (auto s = check_mask_ids(*mask, entry.mask, index.info.mask_ids); !s)
        return s.take_error();
      truth.mask = std::move(*mask);
    }
    frame.truth = std::move(truth);
  }
  return frame;
}

}  // namespace detail

RecordingSource::RecordingSource(std::unique_ptr<detail::RecordingIndex> index)
    : index_(std::move(index)) {
  index_->info.frame_count = static_cast<int>(index_->frames.size());
}

RecordingSource::~RecordingSource() = default;

const SourceInfo& RecordingSource::info() const {
  return index_->info;
}

std::optional<Result<Frame>> RecordingSource::next() {
  if (position_ >= frame_count()) return std::nullopt;
  return read(position_++);
}

int RecordingSource::frame_count() const {
  return static_cast<int>(index_->frames.size());
}

Result<Frame> RecordingSource::read(int position) const {
  if (position < 0 || position >= frame_count()) {
    return fail(index_->dir.string() + ": frame position " + std::to_string(position) +
                " is outside 0.." + std::to_string(frame_count() - 1));
  }
  return detail::read_frame(*index_, index_->frames[static_cast<std::size_t>(position)]);
}

void RecordingSource::seek(int position) {
  position_ = std::clamp(position, 0, frame_count());
}

const std::filesystem::path& RecordingSource::directory() const {
  return index_->dir;
}
const std::vector<std::string>& RecordingSource::problems() const {
  return index_->problems;
}
const std::string& RecordingSource::generator() const {
  return index_->generator;
}
std::optional<std::uint64_t> RecordingSource::seed() const {
  return index_->seed;
}

}  // namespace tofnav::sensor
