#pragma once
// The operating-table setup shared by `handheld` and `thr`: the pelvis phantom lying supine on
// a draped table (world Z up), the pelvic DRF pinned to the right iliac crest, and the cup
// target of a right hip.

#include <Eigen/Geometry>

#include "core/result.hpp"
#include "sim/pelvis.hpp"
#include "sim/scene.hpp"
#include "sim/simulator.hpp"

namespace tofnav::sim::scenes {

struct SurgicalSetup {
  Scene scene;                               ///< table, drape, pelvis, drf (parented to the pelvis)
  PelvisModel pelvis;                        ///< mesh moved into the scene; landmarks kept
  int atlas_subject = kDefaultAtlasSubject;  ///< the pelvis's atlas ID
  Eigen::Isometry3d pelvis_to_world;
  Eigen::Isometry3d drf_to_pelvis;
  Eigen::Vector3d cup_axis_pelvis;  ///< target axis (RI 40, RA 15, right hip)
  double inclination_deg = 40, anteversion_deg = 15;
  Eigen::Vector3d camera_eye_world;  ///< where the camera looks from
  Eigen::Vector3d target_world;      ///< where it looks at (right hip centre)
};

Result<SurgicalSetup> surgical_setup(const SceneRequest& request);

/// Cup axis in the pelvic frame for radiographic inclination / anteversion (Murray 1993), right
/// hip (mirror R for the left).
Eigen::Vector3d cup_axis_from_radiographic(double inclination_rad, double anteversion_rad,
                                           bool right_hip);

/// JSON text of the landmark / target truth of a surgical setup (thr and handheld metadata).
std::string surgical_metadata(const SurgicalSetup& setup, const std::string& scene_name);

}  // namespace tofnav::sim::scenes
