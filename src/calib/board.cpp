#include "calib/board.hpp"

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "calib/json_util.hpp"

namespace tofnav::calib {
namespace {

using detail::field_error;
using detail::get_int;
using detail::get_positive;
using detail::require;

// Predefined ArUco dictionaries of OpenCV 4.6: DICT_4X4_50 (0) ... DICT_ARUCO_ORIGINAL (16),
// then the AprilTag families (17..20).
constexpr int kLastDictionary = 20;

Board parse_charuco(const nlohmann::json& j, const std::string& where, bool plane_file) {
  Board b;
  b.type = Board::Type::charuco;
  b.cols = get_int(require(j, "squares_x", where), detail::join(where, "squares_x"), 3, 200);
  b.rows = get_int(require(j, "squares_y", where), detail::join(where, "squares_y"), 3, 200);
  const std::string square_key = plane_file ? "square_length" : "square_mm";
  const std::string marker_key = plane_file ? "marker_length" : "marker_mm";
  const std::string dict_key = plane_file ? "aruco_dict_name" : "dictionary";
  b.square_mm = get_positive(require(j, square_key, where), detail::join(where, square_key));
  b.marker_mm = get_positive(require(j, marker_key, where), detail::join(where, marker_key));
  if (b.marker_mm >= b.square_mm) {
    field_error(detail::join(where, marker_key), "the marker must be smaller than the square");
  }
  b.dictionary =
      get_int(require(j, dict_key, where), detail::join(where, dict_key), 0, kLastDictionary);
  return b;
}

Board parse(const nlohmann::json& j) {
  if (!j.is_object()) field_error("", "expected a JSON object");
  if (j.contains("shapes")) {  // the Azure Kinect example's plane file
    const auto& shapes = j["shapes"];
    if (!shapes.is_array() || shapes.size() != 1) {
      field_error("shapes", "expected an array of one shape");
    }
    const std::string shape =
        detail::get_string(require(shapes[0], "shape", "shapes[0]"), "shapes[0].shape");
    if (shape != "charuco") field_error("shapes[0].shape", "unsupported shape \"" + shape + "\"");
    return parse_charuco(shapes[0], "shapes[0]", true);
  }
  const std::string type = detail::get_string(require(j, "type", ""), "type");
  if (type == "charuco") return parse_charuco(j, "", false);
  if (type != "chessboard") {
    field_error("type", "expected \"chessboard\" or \"charuco\", got \"" + type + "\"");
  }
  Board b;
  b.cols = get_int(require(j, "cols", ""), "cols", 2, 200);
  b.rows = get_int(require(j, "rows", ""), "rows", 2, 200);
  b.square_mm = get_positive(require(j, "square_mm", ""), "square_mm");
  return b;
}

}  // namespace

Eigen::Vector3d Board::corner(int id) const {
  const int x = id % corners_x(), y = id / corners_x();
  return {x * square_mm, y * square_mm, 0.0};
}

Result<Board> parse_board(std::string_view json_text, const std::string& origin) {
  return detail::parse_json_text<Board>(json_text, origin,
                                        [](const nlohmann::json& j) { return parse(j); });
}

Result<Board> load_board(const std::filesystem::path& path) {
  return detail::load_json_file<Board>(
      path, "board file",
      [](std::string_view text, const std::string& origin) { return parse_board(text, origin); });
}

std::string board_to_json(const Board& b) {
  nlohmann::ordered_json j;
  if (b.type == Board::Type::chessboard) {
    j = {{"type", "chessboard"}, {"cols", b.cols}, {"rows", b.rows}, {"square_mm", b.square_mm}};
  } else {
    j = {{"type", "charuco"},        {"squares_x", b.cols},      {"squares_y", b.rows},
         {"square_mm", b.square_mm}, {"marker_mm", b.marker_mm}, {"dictionary", b.dictionary}};
  }
  return j.dump(2);
}

}  // namespace tofnav::calib
