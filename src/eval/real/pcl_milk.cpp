// `real` dataset pcl-milk-recognition: the milk carton model matched markerless in its scene
// (pose::match_cloud, as `tofnav match` and CloudMatch.MilkCartonAtIdentity). The model is an
// exact subset of the scene (PROVENANCE.md), so the truth is the identity; the tolerances are
// issue 4's acceptance, 2 deg / 2 mm, and >= 95 % of the model within 2 mm.
#include <numbers>

#include "eval/real_dataset.hpp"
#include "io/mesh_io.hpp"
#include "pose/cloud_match.hpp"

namespace tofnav::eval {
namespace {

constexpr const char* kTruth = "PROVENANCE.md: the model is a subset of the scene (identity)";

Result<std::vector<RealMeasure>> measure_milk(const std::filesystem::path& folder) {
  auto model = io::read_mesh(folder / "milk.pcd");
  if (!model) return model.take_error();
  auto scene = io::read_mesh(folder / "milk_cartoon_all_small_clorox.pcd");
  if (!scene) return scene.take_error();
  auto m = pose::match_cloud(*model, 1000, *scene, 1000);
  if (!m) return fail((folder / "milk.pcd").string() + ": match: " + m.error());
  const pose::UnorganizedDetection& d = m->detection;
  if (!d.found) return fail((folder / "milk.pcd").string() + ": the milk carton was not found");
  const Eigen::Isometry3d& pose = d.model_to_scene;
  const double rotation_deg = Eigen::AngleAxisd(pose.linear()).angle() * 180 / std::numbers::pi;
  const double centre_mm = (pose * m->model.centre - m->model.centre).norm();
  using R = ToleranceRule;
  return std::vector<RealMeasure>{
      {"rotation_error", "deg", rotation_deg, 0, R::absolute, 2.0, kTruth},
      {"translation_error", "mm", pose.translation().norm(), 0, R::absolute, 2.0, kTruth},
      {"centre_error", "mm", centre_mm, 0, R::absolute, 2.0, kTruth},
      {"share_within_2mm", "share", d.fit.inlier_share, 1, R::at_least, 0.95, kTruth},
  };
}

const bool registered = register_real_dataset(
    {"pcl-milk-recognition", "milk carton matched in its scene (tofnav match) against the identity",
     measure_milk});

}  // namespace
}  // namespace tofnav::eval
