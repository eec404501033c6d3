#pragma once
// Which model points the camera can see at a pose: those facing it that the model's own
// surface does not hide. A concave part (the inside of the cup) faces the camera from behind
// the rim; counted as visible, its points associate with the rim in front of them and pull
// ICP towards the camera by the noise gate (11 mm on a pmd-class sensor at 400 mm).
//
// The model points are splatted into a z-buffer at the camera's resolution, each over the
// pixels within half a sampling step of it; a point is hidden when the buffer at its pixel is
// nearer than it by more than a pixel's footprint plus a step / cos(incidence) (what a slanted
// surface's own neighbours may lie in front). Deep concavities are found, shallow ones let through.

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "camera/pinhole.hpp"
#include "pose/model.hpp"

namespace tofnav::pose {

class SelfOcclusion {
 public:
  /// visible[k] = 1 when point k of `subset` (of all model points when null) faces the
  /// camera, projects into the image and is not hidden by the model itself.
  void compute(const Model& model, const Eigen::Isometry3d& model_to_camera,
               const camera::PinholeCamera& camera, const std::vector<std::uint32_t>* subset,
               std::vector<std::uint8_t>& visible);

 private:
  std::vector<float> depth_;  ///< z-buffer over the projection's bounding box
  std::vector<Eigen::Vector3f> points_, normals_;
  std::vector<std::int32_t> pixels_;
};

}  // namespace tofnav::pose
