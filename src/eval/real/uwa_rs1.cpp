// `real` datasets uwa-scene-rs1 with uwa-parasaurolophus-model: the parasaurolophus matched in
// the rs1 scan (pose::match_cloud, as `tofnav match` and Rs1.ParasaurolophusFitsTheScan). No
// truth pose ships with the data; the README's criterion (PROVENANCE.md) is that "a large share
// of the model's points lies within a millimetre or two of the scene surface, and the model
// does not float in front of the scanned surface". The bounds are the test's (docs/pose.md):
// >= 35 % within 2 mm, >= 25 % within 1 mm, RMS <= 1 mm, front offset within 0.3 mm, <= 2 %
// of the facing points in free space; the peers' fit (DESIGN.md: OpenCV PPF 0.378) is the
// reference of the 2 mm share.
#include "eval/real_dataset.hpp"
#include "io/mesh_io.hpp"
#include "pose/cloud_match.hpp"

namespace tofnav::eval {
namespace {

// No published figure: the reference is the test's bound on the README's criterion, so the
// difference is the margin.
constexpr const char* kReadme = "uwa-scene-rs1/PROVENANCE.md: README's fit criterion (bound)";

Result<std::vector<RealMeasure>> measure_rs1(const std::filesystem::path& folder) {
  const std::filesystem::path model_file =
      folder.parent_path() / "uwa-parasaurolophus-model" / "parasaurolophus_6700.ply";
  auto model = io::read_mesh(model_file);
  if (!model) return model.take_error();
  auto scene = io::read_mesh(folder / "rs1_normals.ply");
  if (!scene) return scene.take_error();
  auto m = pose::match_cloud(*model, 1, *scene, 1);
  if (!m) return fail(model_file.string() + ": match: " + m.error());
  const pose::UnorganizedDetection& d = m->detection;
  if (!d.found) return fail(model_file.string() + ": the parasaurolophus was not found in rs1");
  using R = ToleranceRule;
  return std::vector<RealMeasure>{
      {"share_within_2mm", "share", d.fit.inlier_share, 0.378, R::at_least, 0.35,
       "DESIGN.md peers: OpenCV PPF3DDetector + ICP 0.378; bound: README criterion"},
      {"share_within_1mm", "share", d.fit.half_share, 0.25, R::at_least, 0.25, kReadme},
      {"inlier_rms", "mm", d.fit.rms_mm, 1.0, R::at_most, 1.0, kReadme},
      {"front_offset", "mm", d.fit.front_offset_mm, 0, R::absolute, 0.3, kReadme},
      {"free_space_share", "share", d.violation_share, 0.02, R::at_most, 0.02, kReadme},
  };
}

const bool registered = register_real_dataset(
    {"uwa-scene-rs1",
     "parasaurolophus (uwa-parasaurolophus-model) matched in rs1 (tofnav match), judged by the "
     "README's fit criterion",
     measure_rs1});

}  // namespace
}  // namespace tofnav::eval
