#include "pose/flip.hpp"

#include <cmath>
#include <numbers>

namespace tofnav::pose {
double flip_evidence(const Verification& v) {
  return v.supported - 2.0 * v.violated - v.misaligned;
}

std::optional<FlipCheck> check_flip(const Model& model, const Eigen::Isometry3d& model_to_camera,
                                    const camera::OrganizedCloud& cloud,
                                    const camera::PinholeCamera& camera, const VerifyParams& params,
                                    const IcpParams* icp, double tolerance_scale) {
  Refine refine;
  if (icp != nullptr) {
    refine = [&](const Eigen::Isometry3d& start) {
      return refine_icp(model, start, cloud, camera, *icp);
    };
  }
  return check_flip(model, model_to_camera, cloud, camera, params, refine, tolerance_scale);
}

std::optional<FlipCheck> check_flip(const Model& model, const Eigen::Isometry3d& model_to_camera,
                                    const camera::OrganizedCloud& cloud,
                                    const camera::PinholeCamera& camera, const VerifyParams& params,
                                    const Refine& refine, double tolerance_scale) {
  FlipCheck out;
  out.refined = static_cast<bool>(refine);
  out.own_verification = verify_pose(model, model.verify_points, model_to_camera, cloud, camera,
                                     params, tolerance_scale);
  out.own = flip_evidence(out.own_verification);
  if (out.own <= 0) return std::nullopt;
  const Eigen::Vector3d axis = model.symmetry_axis.normalized();
  bool first = true;
  // Turned about the bounding-box centre and about the model origin (the cup centre of the
  // impactor), each about two axes across the symmetry axis: x -> c + R (x - c).
  for (const Eigen::Vector3d& pivot : {model.centre, Eigen::Vector3d::Zero().eval()}) {
    Eigen::Vector3d across = axis.unitOrthogonal();
    for (int k = 0; k < 2; ++k) {
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(std::numbers::pi, across).toRotationMatrix();
      Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
      flip.linear() = turn;
      flip.translation() = pivot - turn * pivot;
      IcpResult turned;
      turned.model_to_camera = model_to_camera * flip;
      if (refine) turned = refine(turned.model_to_camera);
      const Verification v = verify_pose(model, model.verify_points, turned.model_to_camera, cloud,
                                         camera, params, tolerance_scale);
      const double e = flip_evidence(v);
      if (first || e > out.flipped) {
        out.flipped = e;
        out.best = turned;
        out.best_verification = v;
        first = false;
      }
      across = axis.cross(across).normalized();
    }
    if (model.centre.norm() < 1e-9) break;  // both pivots are the same
  }
  return out;
}

}  // namespace tofnav::pose
