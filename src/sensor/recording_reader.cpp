// open_recording(): recording.json and groundtruth.jsonl of format v1 (docs/recording-format.md).

#include <cctype>
#include <map>
#include <set>

#include "sensor/file_util.hpp"
#include "sensor/image_io.hpp"
#include "sensor/json_fields.hpp"
#include "sensor/recording.hpp"
#include "sensor/recording_index.hpp"

namespace tofnav::sensor {
namespace {

using detail::FieldError;
using detail::FrameEntry;
using detail::get_integer;
using detail::get_number;
using detail::get_string;
using detail::join;
using detail::RecordingIndex;
using detail::require;
using nlohmann::json;

const json* optional_field(const json& object, std::string_view key) {
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

bool valid_object_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  return true;
}

void parse_header(const json& root, RecordingIndex& index) {
  if (!root.is_object())
    detail::field_error("", std::string("expected an object, got ") + root.type_name());
  const std::string format = get_string(require(root, "format", ""), "format");
  if (format != "tofnav-recording")
    detail::field_error("format", "expected \"tofnav-recording\", got \"" + format + "\"");
  const long long version = get_integer(require(root, "version", ""), "version", 1, 1000000);
  if (version > kRecordingVersion) {
    detail::field_error("version", std::to_string(version) + " is newer than this reader (" +
                                       std::to_string(kRecordingVersion) + ")");
  }
  camera::Rig& rig = index.info.rig;
  rig.depth = detail::get_camera(require(root, "depth_camera", ""), "depth_camera");
  if (const json* color = optional_field(root, "color_camera")) {
    rig.color = detail::get_camera(*color, "color_camera");
    rig.depth_to_color = detail::get_rigid(require(root, "depth_to_color", ""), "depth_to_color");
  } else {
    rig.color = camera::PinholeCamera{};
    rig.color.width = rig.color.height = 0;
    if (const json* t = optional_field(root, "depth_to_color"))
      rig.depth_to_color = detail::get_rigid(*t, "depth_to_color");
  }
  rig.depth_unit_mm = get_number(require(root, "depth_unit_mm", ""), "depth_unit_mm");
  if (!(rig.depth_unit_mm > 0)) detail::field_error("depth_unit_mm", "must be positive");

  if (const json* ids = optional_field(root, "mask_ids")) {
    if (!ids->is_object())
      detail::field_error("mask_ids", std::string("expected an object, got ") + ids->type_name());
    for (const auto& [key, value] : ids->items()) {
      const std::string where = "mask_ids." + key;
      int id = 0;
      for (char c : key) {
        if (!std::isdigit(static_cast<unsigned char>(c)) || id > 255) {
          detail::field_error(where, "key must be an id 1..255");
        }
        id = id * 10 + (c - '0');
      }
      if (key.empty() || id < 1 || id > 255) detail::field_error(where, "key must be an id 1..255");
      const std::string name = get_string(value, where);
      if (name.empty()) detail::field_error(where, "empty object name");
      index.info.mask_ids[id] = name;
    }
  }
  if (const json* models = optional_field(root, "models")) {
    if (!models->is_object())
      detail::field_error("models", std::string("expected an object, got ") + models->type_name());
    for (const auto& [name, value] : models->items()) {
      const std::string where = "models." + name;
      if (!valid_object_name(name))
        detail::field_error(where, "object name must be [A-Za-z0-9_-]+");
      const auto path = index.dir / detail::get_relative_path(value, where);
      if (Status inside = detail::check_inside(index, path); !inside) {
        index.problems.push_back(inside.error() + " (" + where + ", not used)");
        continue;
      }
      index.info.models[name] = path;
      std::error_code ec;
      if (!std::filesystem::is_regular_file(path, ec))
        index.problems.push_back(path.string() + ": missing model file (" + where + ")");
    }
  }
  if (const json* d = optional_field(root, "description"))
    index.info.description = get_string(*d, "description");
  if (index.info.description.empty()) index.info.description = "recording " + index.dir.string();
  if (const json* g = optional_field(root, "generator"))
    index.generator = get_string(*g, "generator");
  if (const json* s = optional_field(root, "seed")) {
    if (!s->is_number_unsigned() && !(s->is_number_integer() && s->get<long long>() >= 0))
      detail::field_error("seed", "expected a non-negative integer");
    index.seed = s->get<std::uint64_t>();
  }
}

FrameEntry parse_frame(const json& value, const std::string& where, const RecordingIndex& index) {
  if (!value.is_object())
    detail::field_error(where, std::string("expected an object, got ") + value.type_name());
  FrameEntry e;
  e.index = static_cast<int>(
      get_integer(require(value, "index", where), join(where, "index"), 0, 2147483647));
  e.t_ms = get_number(require(value, "t_ms", where), join(where, "t_ms"));
  e.depth =
      index.dir / detail::get_relative_path(require(value, "depth", where), join(where, "depth"));
  auto optional_path = [&](const char* key) -> std::filesystem::path {
    const json* p = optional_field(value, key);
    return p ? index.dir / detail::get_relative_path(*p, join(where, key))
             : std::filesystem::path();
  };
  e.amplitude = optional_path("amplitude");
  e.color = optional_path("color");
  e.mask = optional_path("mask");
  if (!e.color.empty() && !index.info.rig.has_color())
    detail::field_error(join(where, "color"),
                        "colour image, but the recording has no color_camera");
  return e;
}

void parse_frames(const json& root, RecordingIndex& index, const std::string& file) {
  const json& frames = require(root, "frames", "");
  if (!frames.is_array())
    detail::field_error("frames", std::string("expected an array, got ") + frames.type_name());
  const FrameEntry* last_good = nullptr;
  index.frames.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string where = "frames[" + std::to_string(i) + "]";
    FrameEntry e;
    try {
      e = parse_frame(frames[i], where, index);
      if (last_good && e.index <= last_good->index) {
        detail::field_error(join(where, "index"), std::to_string(e.index) + " does not follow " +
                                                      std::to_string(last_good->index) +
                                                      " (indices must increase)");
      }
      if (last_good && e.t_ms < last_good->t_ms) {
        detail::field_error(join(where, "t_ms"), std::to_string(e.t_ms) + " is before " +
                                                     std::to_string(last_good->t_ms) +
                                                     " of the previous frame");
      }
    } catch (const FieldError& error) {
      e.problem = file + ": " + error.message;
      index.problems.push_back(e.problem);
    }
    index.frames.push_back(std::move(e));
    if (index.frames.back().problem.empty()) last_good = &index.frames.back();
  }
}

std::map<std::string, ObjectTruth> parse_objects(const json& value, const std::string& where) {
  if (!value.is_object())
    detail::field_error(where, std::string("expected an object, got ") + value.type_name());
  std::map<std::string, ObjectTruth> objects;
  for (const auto& [name, object] : value.items()) {
    const std::string w = join(where, name);
    if (name.empty()) detail::field_error(w, "empty object name");
    ObjectTruth truth;
    truth.to_camera = detail::get_rigid(require(object, "to_camera", w), join(w, "to_camera"));
    truth.visible_fraction =
        get_number(require(object, "visible_fraction", w), join(w, "visible_fraction"));
    if (truth.visible_fraction < 0.0 || truth.visible_fraction > 1.0)
      detail::field_error(join(w, "visible_fraction"), "must be in [0, 1]");
    objects[name] = truth;
  }
  return objects;
}

/// groundtruth.jsonl: one line per frame; a line that does not parse is a problem; a frame
/// without its line is damaged (its truth would be lost silently otherwise).
void read_groundtruth(const std::filesystem::path& path, RecordingIndex& index) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return;
  auto text = read_text_file(path);
  if (!text) {
    for (auto& e : index.frames)
      if (e.problem.empty()) e.problem = text.error();
    index.problems.push_back(text.error());
    return;
  }
  std::map<int, std::size_t> position_of;
  for (std::size_t i = 0; i < index.frames.size(); ++i)
    if (index.frames[i].problem.empty()) position_of[index.frames[i].index] = i;
  std::map<int, int> line_of;  // frame index -> line that gave it
  std::string unparsed;        // line numbers of lines whose frame is unknown
  std::size_t begin = 0;
  for (int line = 1; begin < text->size(); ++line) {
    std::size_t end = text->find('\n', begin);
    if (end == std::string::npos) end = text->size();
    const std::string_view content(text->data() + begin, end - begin);
    begin = end + 1;
    if (content.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    const std::string where = path.string() + ": line " + std::to_string(line);
    int frame_index = -1;
    try {
      const json value = detail::parse_json(content);
      frame_index =
          static_cast<int>(get_integer(require(value, "index", ""), "index", 0, 2147483647));
      const auto it = position_of.find(frame_index);
      if (it == position_of.end()) {
        index.problems.push_back(where + ": frame " + std::to_string(frame_index) +
                                 " is not in recording.json (line ignored)");
        continue;
      }
      FrameEntry& entry = index.frames[it->second];
      if (const auto prev = line_of.find(frame_index); prev != line_of.end()) {
        detail::field_error("index", "frame " + std::to_string(frame_index) + " already has line " +
                                         std::to_string(prev->second));
      }
      line_of[frame_index] = line;
      entry.objects = parse_objects(require(value, "objects", ""), "objects");
    } catch (const FieldError& error) {
      const std::string message = where + ": " + error.message;
      index.problems.push_back(message);
      const auto it = position_of.find(frame_index);
      if (frame_index >= 0 && it != position_of.end()) {
        index.frames[it->second].problem = message;
        line_of.emplace(frame_index, line);
      } else {
        unparsed += (unparsed.empty() ? "" : ", ") + std::to_string(line);
      }
    }
  }
  for (auto& e : index.frames) {
    if (!e.problem.empty() || e.objects) continue;
    e.problem = path.string() + ": no line for frame " + std::to_string(e.index);
    if (!unparsed.empty()) e.problem += " (unreadable line(s): " + unparsed + ")";
    index.problems.push_back(e.problem);
  }
}

void note_missing_files(RecordingIndex& index) {
  for (const auto& e : index.frames) {
    if (!e.problem.empty()) continue;
    for (const auto* p : {&e.depth, &e.amplitude, &e.color, &e.mask}) {
      std::error_code ec;
      if (!p->empty() && !std::filesystem::is_regular_file(*p, ec))
        index.problems.push_back(p->string() + ": missing file (frame " + std::to_string(e.index) +
                                 ")");
    }
  }
}

/// recording.json's text and the first readable frame's depth file (its bytes, not its name).
std::string content_id(const std::string& header_text, const RecordingIndex& index) {
  const auto* text = reinterpret_cast<const std::uint8_t*>(header_text.data());
  std::uint64_t hash = fnv1a64({text, header_text.size()});
  for (const FrameEntry& e : index.frames) {
    if (!e.problem.empty()) continue;
    const auto& cam = index.info.rig.depth;
    const ReadLimit limit = frame_read_limit(cam.width, cam.height, 2);
    if (auto bytes = read_whole_file(e.depth, limit.bytes, limit.what))
      hash = fnv1a64(*bytes, hash);
    break;
  }
  return hex64(hash);
}

}  // namespace

Result<std::unique_ptr<RecordingSource>> open_recording(const std::filesystem::path& dir) {
  const auto file = dir / "recording.json";
  auto text = read_text_file(file);
  if (!text) return text.take_error();
  auto index = std::make_unique<RecordingIndex>();
  index->dir = dir;
  std::error_code ec;
  index->contained_in = std::filesystem::canonical(dir, ec);
  if (ec) return fail(dir.string() + ": " + ec.message());
  try {
    const json root = detail::parse_json(*text);
    parse_header(root, *index);
    parse_frames(root, *index, file.string());
  } catch (const FieldError& error) {
    return fail(file.string() + ": " + error.message);
  } catch (const json::exception& error) {
    return fail(file.string() + ": " + error.what());
  }
  try {
    read_groundtruth(dir / "groundtruth.jsonl", *index);
  } catch (const json::exception& error) {
    return fail((dir / "groundtruth.jsonl").string() + ": " + error.what());
  }
  note_missing_files(*index);
  index->info.content_id = content_id(*text, *index);
  return std::make_unique<RecordingSource>(std::move(index));
}

}  // namespace tofnav::sensor
