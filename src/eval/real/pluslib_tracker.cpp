// `real` dataset pluslib-tracker-recordings: the landmark phantom registered from the recorded
// stylus pivots (drf::pivot_groups, geometry::horn_fit; as
// PlusLandmarkRegistration.HornAgreesWithThePlusBaseline) against PLUS's own baseline result
// (PROVENANCE.md): config/PhantomRegistrationLandmarkDetection.results.xml's Phantom ->
// Reference (Error 0.198 mm), with the stylus calibration and the 8 landmarks of
// config/PlusDeviceSet_fCal_Sim_RecordPhantomLandmarks.xml. Tolerances of the test: FRE below
// 0.5 mm, translation and every landmark within 0.5 mm of the baseline's.
#include <algorithm>

#include "drf/landmark_pivots.hpp"
#include "eval/real/plus_config.hpp"
#include "eval/real_dataset.hpp"
#include "geometry/best_fit.hpp"
#include "io/plus_sequence.hpp"

namespace tofnav::eval {
namespace {

namespace fs = std::filesystem;

/// The stylus tip and rotation in the reference frame, per frame.
Result<std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Matrix3d>>> tips(
    const fs::path& file, const Eigen::Matrix4d& tip_to_stylus) {
  auto seq = io::read_plus_sequence(file);
  if (!seq) return seq.take_error();
  std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Matrix3d>> out;
  for (const auto& f : seq->frames) {
    const auto ref = f.valid_transform("ReferenceToTracker");
    const auto sty = f.valid_transform("StylusToTracker");
    if (!ref || !sty) continue;
    const Eigen::Matrix4d tip = ref->inverse() * *sty * tip_to_stylus;
    out.first.push_back(tip.block<3, 1>(0, 3));
    out.second.push_back(tip.topLeftCorner<3, 3>());
  }
  return out;
}

Result<std::vector<RealMeasure>> measure_plus(const fs::path& folder) {
  const fs::path setup = folder / "config" / "PlusDeviceSet_fCal_Sim_RecordPhantomLandmarks.xml";
  const fs::path results = folder / "config" / "PhantomRegistrationLandmarkDetection.results.xml";
  auto stylus = plus_transform(setup, "StylusTip", "Stylus");
  if (!stylus) return stylus.take_error();
  auto landmarks = plus_landmarks(setup);
  if (!landmarks) return landmarks.take_error();
  auto baseline = plus_transform(results, "Phantom", "Reference");
  if (!baseline) return baseline.take_error();
  const fs::path rec = folder / "EightLandmarkPointsTrackedForPhantomRegistration.igs.mha";
  auto t = tips(rec, stylus->from_to_to.matrix());
  if (!t) return t.take_error();
  const std::vector<drf::StillGroup> groups = drf::pivot_groups(t->first, t->second);
  if (groups.size() != landmarks->size())
    return fail(rec.string() + ": " + std::to_string(groups.size()) + " pivots found, " +
                std::to_string(landmarks->size()) + " landmarks in " + setup.filename().string());
  std::vector<Eigen::Vector3d> measured;
  for (const drf::StillGroup& g : groups) measured.push_back(g.mean);
  const geometry::RigidFit fit = geometry::horn_fit(*landmarks, measured);
  if (!fit.ok) return fail(rec.string() + ": the pivots are degenerate (Horn fit failed)");
  const Eigen::Isometry3d& b = baseline->from_to_to;
  double worst = 0;
  for (const Eigen::Vector3d& x : *landmarks)
    worst = std::max(worst, (fit.source_to_target * x - b * x).norm());
  using R = ToleranceRule;
  const std::string src = "config/PhantomRegistrationLandmarkDetection.results.xml";
  return std::vector<RealMeasure>{
      {"registration_fre", "mm", fit.rms, baseline->error, R::at_most, 0.5, src + " (Error)"},
      {"translation_difference", "mm",
       (fit.source_to_target.translation() - b.translation()).norm(), 0, R::absolute, 0.5,
       src + " (Phantom to Reference)"},
      {"largest_landmark_difference", "mm", worst, 0, R::absolute, 0.5,
       src + " (Phantom to Reference)"}};
}

const bool registered = register_real_dataset(
    {"pluslib-tracker-recordings",
     "landmark phantom registered from the stylus pivots (Horn) against PLUS's baseline",
     measure_plus});

}  // namespace
}  // namespace tofnav::eval
