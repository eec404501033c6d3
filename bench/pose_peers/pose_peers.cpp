// pose_peers [--json OUT] [--opencv-step S]: on the UWA rs1 scene with the parasaurolophus
// (and, with --milk, the PCL milk scene), runs tofnav's unorganised-cloud detection and OpenCV's
// PPF3DDetector + ICP on the same points in the same run, and prints time and fit per engine.
// Fit is measured the same way for every pose (pose/unorganized.hpp measure_fit: the share of
// tofnav's model samples within 2 mm of a scene point, and their RMS); with ground truth (milk:
// identity), also the pose error. rs1 has no ground truth: the poses are compared by fit and
// with each other.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/surface_matching.hpp>
#include <opencv2/surface_matching/ppf_helpers.hpp>

#include "io/mesh_io.hpp"
#include "pose/cloud_match.hpp"

namespace {

using tofnav::pose::Fit;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Case {
  std::string name, model, scene;
  double model_scale = 1, scene_scale = 1;  // to mm
  std::optional<Eigen::Isometry3d> truth;
};

struct EngineResult {
  std::string engine;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Fit fit;
  double train_ms = 0, match_ms = 0, icp_ms = 0;
  double total_ms() const { return train_ms + match_ms + icp_ms; }
};

/// N x 6 float (x y z nx ny nz, normals unit) in mm, as OpenCV's loadPLYSimple gives.
cv::Mat to_cv(const tofnav::geometry::Mesh& mesh, double scale, const Eigen::Vector3f& viewpoint,
              bool need_normals) {
  std::vector<int> keep;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (mesh.vertices[i].allFinite()) keep.push_back(int(i));
  cv::Mat out(int(keep.size()), 6, CV_32F, cv::Scalar(0));
  for (int r = 0; r < out.rows; ++r) {
    const Eigen::Vector3f p = mesh.vertices[keep[r]] * float(scale);
    for (int k = 0; k < 3; ++k) out.at<float>(r, k) = p[k];
    if (mesh.has_normals()) {
      const Eigen::Vector3f n = mesh.normals[keep[r]].normalized();
      for (int k = 0; k < 3; ++k) out.at<float>(r, 3 + k) = n[k];
    }
  }
  if (need_normals && !mesh.has_normals()) {
    cv::Mat with;
    cv::ppf_match_3d::computeNormalsPC3d(out.colRange(0, 3).clone(), with, 10, true,
                                         cv::Vec3f(viewpoint.x(), viewpoint.y(), viewpoint.z()));
    return with;
  }
  return out;
}

Eigen::Isometry3d from_cv(const cv::Matx44d& m) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t.matrix()(r, c) = m(r, c);
  return t;
}

double rotation_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / std::numbers::pi;
}

nlohmann::ordered_json run_case(const Case& c, double opencv_step, int opencv_poses) {
  auto model = tofnav::io::read_mesh(c.model);
  auto scene = tofnav::io::read_mesh(c.scene);
  if (!model || !scene) {
    std::fprintf(stderr, "pose_peers: %s\n", (!model ? model : scene).error().c_str());
    std::exit(1);
  }
  std::vector<EngineResult> results;

  // tofnav: model, scene preparation and detection (with ICP), all timed.
  auto t0 = Clock::now();
  auto match = tofnav::pose::match_cloud(*model, c.model_scale, *scene, c.scene_scale);
  const double tofnav_ms = ms_since(t0);
  if (!match) {
    std::fprintf(stderr, "pose_peers: %s: tofnav: %s\n", c.name.c_str(), match.error().c_str());
    std::exit(1);
  }
  const auto& m = *match;
  EngineResult ours;
  ours.engine = "tofnav";
  ours.pose = m.detection.model_to_scene;
  ours.fit = m.detection.fit;
  ours.train_ms = m.model_ms;
  ours.match_ms = tofnav_ms - m.model_ms;
  results.push_back(ours);

  // OpenCV: PPF3DDetector (Drost et al. voting) + its ICP on the best poses, as in its sample.
  const cv::Mat cv_model = to_cv(*model, c.model_scale, Eigen::Vector3f::Zero(), true);
  const cv::Mat cv_scene = to_cv(*scene, c.scene_scale, Eigen::Vector3f::Zero(), true);
  EngineResult peer;
  peer.engine = "opencv-ppf+icp";
  t0 = Clock::now();
  cv::ppf_match_3d::PPF3DDetector detector(opencv_step, 0.05);
  detector.trainModel(cv_model);
  peer.train_ms = ms_since(t0);
  t0 = Clock::now();
  std::vector<cv::ppf_match_3d::Pose3DPtr> poses;
  detector.match(cv_scene, poses, 1.0 / 40.0, 0.05);
  peer.match_ms = ms_since(t0);
  t0 = Clock::now();
  std::vector<cv::ppf_match_3d::Pose3DPtr> best(
      poses.begin(), poses.begin() + std::min<std::size_t>(poses.size(), opencv_poses));
  cv::ppf_match_3d::ICP icp(100, 0.005f, 2.5f, 8);
  if (!best.empty()) icp.registerModelToScene(cv_model, cv_scene, best);
  peer.icp_ms = ms_since(t0);
  // The best OpenCV pose by the common fit measure.
  bool any = false;
  for (const auto& p : best) {
    const Eigen::Isometry3d pose = from_cv(p->pose);
    const Fit fit = tofnav::pose::measure_fit(m.model, pose, m.scene.full, 2.0, m.scene.viewpoint);
    if (!any || fit.inliers > peer.fit.inliers) peer.pose = pose, peer.fit = fit, any = true;
  }
  results.push_back(peer);

  nlohmann::ordered_json out = {{"case", c.name},
                                {"model", c.model},
                                {"scene", c.scene},
                                {"engines", nlohmann::ordered_json::array()}};
  std::printf("\n%s  (fit: model samples within 2 mm of the scene)\n", c.name.c_str());
  std::printf("%-16s %9s %9s %9s %9s %8s %8s %8s %8s %9s %9s\n", "engine", "train ms", "match ms",
              "icp ms", "total ms", "<2 mm", "<1 mm", "RMS mm", "front mm", "rot deg", "trans mm");
  for (const auto& r : results) {
    nlohmann::ordered_json e = {{"engine", r.engine},
                                {"train_ms", r.train_ms},
                                {"match_ms", r.match_ms},
                                {"icp_ms", r.icp_ms},
                                {"total_ms", r.total_ms()},
                                {"inlier_share", r.fit.inlier_share},
                                {"rms_mm", r.fit.rms_mm},
                                {"share_within_1mm", r.fit.half_share},
                                {"front_offset_mm", r.fit.front_offset_mm}};
    nlohmann::ordered_json pose = nlohmann::ordered_json::array();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) pose.push_back(r.pose.matrix()(i, j));
    e["model_to_scene"] = pose;
    double rot = NAN, trans = NAN;
    if (c.truth) {
      rot = rotation_deg(*c.truth, r.pose);
      trans = (c.truth->translation() - r.pose.translation()).norm();
      e["rotation_error_deg"] = rot;
      e["translation_error_mm"] = trans;
    }
    std::printf("%-16s %9.0f %9.0f %9.0f %9.0f %7.1f%% %7.1f%% %8.3f %8.3f %9.3f %9.3f\n",
                r.engine.c_str(), r.train_ms, r.match_ms, r.icp_ms, r.total_ms(),
                100 * r.fit.inlier_share, 100 * r.fit.half_share, r.fit.rms_mm,
                r.fit.front_offset_mm, rot, trans);
    out["engines"].push_back(e);
  }
  const double ratio = results[1].total_ms() / results[0].total_ms();
  const double rot_gap = rotation_deg(results[0].pose, results[1].pose);
  const double centre_gap =
      (results[0].pose * m.model.centre - results[1].pose * m.model.centre).norm();
  std::printf(
      "speed ratio (opencv total / tofnav total): %.1fx; poses differ by %.3f deg, "
      "%.3f mm at the model centre\n",
      ratio, rot_gap, centre_gap);
  out["speed_ratio"] = ratio;
  out["pose_gap"] = {{"rotation_deg", rot_gap}, {"centre_mm", centre_gap}};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each table line as soon as it is known
  std::string json_path, data = TOFNAV_DATA_DIR;
  double opencv_step = 0.025;
  int opencv_poses = 2;
  bool milk = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc)
      json_path = argv[++i];
    else if (a == "--data" && i + 1 < argc)
      data = argv[++i];
    else if (a == "--opencv-step" && i + 1 < argc)
      opencv_step = std::stod(argv[++i]);
    else if (a == "--opencv-poses" && i + 1 < argc)
      opencv_poses = std::stoi(argv[++i]);
    else if (a == "--milk")
      milk = true;
    else {
      std::fprintf(stderr,
                   "usage: pose_peers [--json OUT] [--data DIR] [--opencv-step S (0.025)] "
                   "[--opencv-poses N (2)] [--milk]\n");
      return a == "--help" ? 0 : 1;
    }
  }
  std::vector<Case> cases;
  cases.push_back({"uwa-rs1 parasaurolophus",
                   data + "/uwa-parasaurolophus-model/parasaurolophus_6700.ply",
                   data + "/uwa-scene-rs1/rs1_normals.ply", 1, 1, std::nullopt});
  if (milk) {
    cases.push_back({"pcl milk", data + "/pcl-milk-recognition/milk.pcd",
                     data + "/pcl-milk-recognition/milk_cartoon_all_small_clorox.pcd", 1000, 1000,
                     Eigen::Isometry3d::Identity()});
  }
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (const Case& c : cases) all.push_back(run_case(c, opencv_step, opencv_poses));
  if (!json_path.empty()) {
    std::ofstream out(json_path);
    if (!out) {
      std::fprintf(stderr, "pose_peers: %s: cannot open for writing\n", json_path.c_str());
      return 1;
    }
    out << all.dump(2) << '\n';
  }
  return 0;
}
