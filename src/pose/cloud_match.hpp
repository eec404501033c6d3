#pragma once
// One call from a model cloud/mesh and a scene cloud to a pose: build the model, prepare the
// scene, detect (unorganized.hpp), with the time of each step.

#include "pose/unorganized.hpp"

namespace tofnav::pose {

struct CloudMatchParams {
  /// A generic object: no rotational symmetry unless set.
  ModelParams model = [] {
    ModelParams p;
    p.symmetric_about_z = false;
    return p;
  }();
  /// Pairs and verification use model points thinned to this x the sample step (when
  /// model.verify_step_mm is 0): the pair table grows with its inverse fourth power.
  double verify_step_factor = 2.5;
  UnorganizedParams detect;
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  ///< the sensor of the scene (and of a
                                                        ///< bare-point model)
  double scene_normal_radius_mm = 0;                    ///< 0 = 2 x model step
  bool use_cloud_normals = true;
};

struct CloudMatch {
  Model model;
  Scene scene;
  UnorganizedDetection detection;
  double model_ms = 0, scene_ms = 0, detect_ms = 0;
  double total_ms() const { return model_ms + scene_ms + detect_ms; }
};

/// `*_scale` multiplies coordinates into mm (1000 for metres).
Result<CloudMatch> match_cloud(const geometry::Mesh& model, double model_scale,
                               const geometry::Mesh& scene, double scene_scale,
                               const CloudMatchParams& params = {});

}  // namespace tofnav::pose
