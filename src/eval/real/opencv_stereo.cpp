// `real` dataset opencv-stereo-chessboard: OpenCV's stereo sample images calibrated with
// calib::calibrate_intrinsics / calibrate_stereo (as `tofnav calibrate` and
// OpenCvStereoChessboard.*), against OpenCV's published results in the folder:
// left_intrinsics.yml (the left camera, CALIB_FIX_ASPECT_RATIO, cornerSubPix 11 / 0.1: fx fy
// cx cy within 0.5 %, the RMS within 0.01 px) and intrinsics.yml (stereo_calib's joint
// calibration, cornerSubPix 11 / 0.01: f and both principal points within 0.5 %). The folder
// holds no published extrinsics (no extrinsics.yml), so the baseline is not compared.
#include <string>

#include "calib/detect.hpp"
#include "calib/intrinsics.hpp"
#include "calib/stereo.hpp"
#include "eval/real/opencv_yml.hpp"
#include "eval/real_dataset.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;
using R = ToleranceRule;

const char* const kViews[] = {"01", "02", "03", "04", "05", "06", "07",
                              "08", "09", "11", "12", "13", "14"};

calib::Board board_9x6() {
  calib::Board b;
  b.cols = 9, b.rows = 6, b.square_mm = 25;
  return b;
}

Result<std::vector<calib::BoardView>> views(const fs::path& folder, const std::string& side,
                                            double epsilon) {
  calib::DetectOptions o;
  o.subpix_window = 11;
  o.subpix_epsilon = epsilon;
  std::vector<calib::BoardView> out;
  for (const char* v : kViews) {
    const std::string name = side + v + ".jpg";
    auto gray = calib::read_gray(folder / name);
    if (!gray) return gray.take_error();
    out.push_back({name, calib::detect_board(*gray, board_9x6(), o)});
  }
  return out;
}

Result<std::vector<RealMeasure>> left_measures(const fs::path& folder) {
  const fs::path ref = folder / "left_intrinsics.yml";
  auto k = yml_matrix(ref, "camera_matrix", 3, 3);
  if (!k) return k.take_error();
  auto rms = yml_number(ref, "avg_reprojection_error");
  if (!rms) return rms.take_error();
  auto left = views(folder, "left", 0.1);
  if (!left) return left.take_error();
  calib::IntrinsicsOptions o;
  o.fix_aspect_ratio = true;  // left_intrinsics.yml: flags 2
  auto r = calib::calibrate_intrinsics(*left, board_9x6(), 640, 480, o);
  if (!r) return fail(ref.string() + ": left calibration: " + r.error());
  const camera::PinholeCamera& c = r->camera;
  const std::string src = "left_intrinsics.yml";
  return std::vector<RealMeasure>{
      {"left_fx", "px", c.fx, k->at<double>(0, 0), R::relative, 0.005, src},
      {"left_fy", "px", c.fy, k->at<double>(1, 1), R::relative, 0.005, src},
      {"left_cx", "px", c.cx, k->at<double>(0, 2), R::relative, 0.005, src},
      {"left_cy", "px", c.cy, k->at<double>(1, 2), R::relative, 0.005, src},
      {"left_reprojection_rms", "px", r->rms_px, *rms, R::absolute, 0.01, src}};
}

Result<std::vector<RealMeasure>> stereo_measures(const fs::path& folder) {
  const fs::path ref = folder / "intrinsics.yml";
  auto m1 = yml_matrix(ref, "M1", 3, 3);
  if (!m1) return m1.take_error();
  auto m2 = yml_matrix(ref, "M2", 3, 3);
  if (!m2) return m2.take_error();
  auto left = views(folder, "left", 0.01), right = views(folder, "right", 0.01);
  if (!left) return left.take_error();
  if (!right) return right.take_error();
  std::vector<calib::StereoPair> pairs;
  for (std::size_t i = 0; i < left->size(); ++i)
    if ((*left)[i].detection.found() && (*right)[i].detection.found())
      pairs.push_back({(*left)[i].name, (*left)[i].detection, (*right)[i].detection});
  // stereo_calib's flags: same focal length, aspect fixed, no tangential distortion, no k3.
  calib::StereoOptions joint;
  joint.fix_intrinsics = false;
  joint.use_intrinsic_guess = false;
  joint.same_focal_length = joint.fix_aspect_ratio = joint.zero_tangent = joint.fix_k3 = true;
  // Each camera's own calibration numbers the corners of each pair (as the test does).
  calib::IntrinsicsOptions mono;
  mono.fix_aspect_ratio = true;
  auto l = calib::calibrate_intrinsics(*left, board_9x6(), 640, 480, mono);
  auto r = calib::calibrate_intrinsics(*right, board_9x6(), 640, 480, mono);
  if (!l || !r) return fail(ref.string() + ": mono calibration: " + (l ? r.error() : l.error()));
  auto s = calib::calibrate_stereo(pairs, board_9x6(), l->camera, r->camera, joint);
  if (!s) return fail(ref.string() + ": stereo calibration: " + s.error());
  const std::string src = "intrinsics.yml";
  return std::vector<RealMeasure>{
      {"stereo_f", "px", s->a.fx, m1->at<double>(0, 0), R::relative, 0.005, src},
      {"stereo_left_cx", "px", s->a.cx, m1->at<double>(0, 2), R::relative, 0.005, src},
      {"stereo_left_cy", "px", s->a.cy, m1->at<double>(1, 2), R::relative, 0.005, src},
      {"stereo_right_cx", "px", s->b.cx, m2->at<double>(0, 2), R::relative, 0.005, src},
      {"stereo_right_cy", "px", s->b.cy, m2->at<double>(1, 2), R::relative, 0.005, src}};
}

Result<std::vector<RealMeasure>> measure_stereo(const fs::path& folder) {
  auto left = left_measures(folder);
  if (!left) return left.take_error();
  auto stereo = stereo_measures(folder);
  if (!stereo) return stereo.take_error();
  left->insert(left->end(), stereo->begin(), stereo->end());
  return left;
}

const bool registered = register_real_dataset(
    {"opencv-stereo-chessboard",
     "left intrinsics and the joint stereo calibration (tofnav calibrate) against OpenCV's "
     "left_intrinsics.yml and intrinsics.yml",
     measure_stereo});

}  // namespace
}  // namespace tofnav::eval
