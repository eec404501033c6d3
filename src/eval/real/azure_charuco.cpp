// `real` dataset azure-kinect-charuco-calibration: the 30 colour images of the ChArUco board
// calibrated with calib::calibrate_intrinsics (as `tofnav calibrate` and
// AzureKinectCharuco.ColourIntrinsicsAgreeWithTheAuthorsCalibration) against the authors'
// calibration/calib.yml: fx fy cx cy within 1 % (their model is OpenCV's rational one with 8
// coefficients, ours k1 k2 p1 p2 k3), the RMS below 2 px. (The IR / colour registration test
// has bounds only, no published extrinsics, and is not part of this job.)
#include <string>

#include "calib/board.hpp"
#include "calib/detect.hpp"
#include "calib/intrinsics.hpp"
#include "eval/real/opencv_yml.hpp"
#include "eval/real_dataset.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

Result<std::vector<RealMeasure>> measure_charuco(const fs::path& folder) {
  const fs::path ref = folder / "calibration" / "calib.yml";
  auto k = yml_matrix(ref, "K", 3, 3);
  if (!k) return k.take_error();
  auto board = calib::load_board(folder / "board" / "plane.json");
  if (!board) return board.take_error();
  std::vector<calib::BoardView> views;
  for (int i = 0; i < 30; ++i) {
    const std::string name = "color-" + std::to_string(i) + ".jpg";
    auto gray = calib::read_gray(folder / "calibration" / name);
    if (!gray) return gray.take_error();
    views.push_back({name, calib::detect_board(*gray, *board)});
  }
  auto r = calib::calibrate_intrinsics(views, *board, 4096, 3072);
  if (!r) return fail(ref.string() + ": colour calibration: " + r.error());
  const camera::PinholeCamera& c = r->camera;
  using R = ToleranceRule;
  const std::string src = "calibration/calib.yml";
  return std::vector<RealMeasure>{
      {"colour_fx", "px", c.fx, k->at<double>(0, 0), R::relative, 0.01, src},
      {"colour_fy", "px", c.fy, k->at<double>(1, 1), R::relative, 0.01, src},
      {"colour_cx", "px", c.cx, k->at<double>(0, 2), R::relative, 0.01, src},
      {"colour_cy", "px", c.cy, k->at<double>(1, 2), R::relative, 0.01, src},
      {"colour_reprojection_rms", "px", r->rms_px, 2.0, R::at_most, 2.0,
       "bound of the test (calib.yml holds no RMS)"}};
}

const bool registered = register_real_dataset(
    {"azure-kinect-charuco-calibration",
     "colour intrinsics from 30 ChArUco images (tofnav calibrate) against the authors' calib.yml",
     measure_charuco});

}  // namespace
}  // namespace tofnav::eval
