#pragma once
// The pelvis phantom: a JHU atlas subject (subject 2 by default; left and right hip bones and
// sacrum, CT coordinates, LPS-like), moved into the pelvic frame of DESIGN.md (patient RAS; R =
// unit(ASIS_r - ASIS_l), S = the part of (ASIS midpoint - pubic symphysis) orthogonal to R,
// A = S x R), origin at the ASIS midpoint.
//
// Landmarks: until the navigation module's data/pelvis/jhu-landmarks.json exists, the
// simulator picks them itself as the vertices where the anterior pelvic plane touches the
// bone (the supporting plane of ASIS and pubic tubercles), refined twice. The scenes' truth
// uses these positions, so navigation checks stay consistent whatever the choice.

#include <filesystem>

#include <Eigen/Geometry>

#include "core/result.hpp"
#include "geometry/mesh.hpp"

namespace tofnav::sim {

struct PelvisLandmarks {
  int asis_right = -1, asis_left = -1;  ///< vertex indices in PelvisModel::mesh
  int pubic_right = -1, pubic_left = -1;
  Eigen::Vector3d asis_right_mm, asis_left_mm, pubic_right_mm, pubic_left_mm;  ///< pelvic frame
  Eigen::Vector3d hip_centre_right_mm, hip_centre_left_mm;  ///< acetabulum centres (fit)
  double acetabulum_radius_right_mm = 0, acetabulum_radius_left_mm = 0;
};

struct PelvisModel {
  geometry::Mesh mesh;  ///< pelvic frame, mm (left + right hip bone + sacrum)
  PelvisLandmarks landmarks;
  Eigen::Isometry3d ct_to_pelvis = Eigen::Isometry3d::Identity();
  std::string source;  ///< files it came from
};

/// The atlas subject the scenes use unless asked for another (SceneRequest::atlas_subject).
inline constexpr int kDefaultAtlasSubject = 2;

/// Loads subject `subject` (atlas ID: shared/data holds 2, 3, 4, 5, 6, 8, 9, 10) of
/// `data_dir`/pelvis-atlas-jhu; a subject without files is an error naming the missing file.
Result<PelvisModel> load_pelvis(const std::filesystem::path& data_dir,
                                int subject = kDefaultAtlasSubject);

}  // namespace tofnav::sim
