#pragma once
// Multipath interference, one diffuse bounce: light of the camera's source lit surface point
// P1, P1 reflected it diffusely to P2, and P2 to the pixel that sees P2. Per point P2 the
// indirect irradiance relative to the source's intensity is, with cosine-weighted directions
// from P2 (Monte Carlo over the hemisphere; Fuchs 2010, Jimenez et al. 2014 for the light
// transport):
//   G(k) = 1/N sum_i V_i rho_1 cos(theta_1) / d_1^2 exp(j k e_i),
//   e_i = (d_1 + |P1 - P2| - d_2) / 2 (the extra distance of the path),
// V_i = P1 seen by the source, theta_1 = incidence of the source at P1. A pixel's indirect
// return relative to its direct one is R(k) = G(k) x (its diffuse albedo / its direct
// reflectance): a frontal Lambertian pixel's is G d_2^2 / cos(theta_2). The pixel then measures
// P_k = direct (1 + R(k)) at each modulation frequency.
// G is estimated on a coarse grid of centre rays and interpolated among grid points on the same
// object: G, not R, is interpolated, because R grows as 1 / cos(theta_2) towards an object's
// silhouette while the light falling on the surface does not.

#include <array>
#include <complex>
#include <vector>

#include <Eigen/Geometry>

#include "camera/pinhole.hpp"
#include "sim/artefacts.hpp"
#include "sim/phase_unwrap.hpp"
#include "sim/raycaster.hpp"

namespace tofnav::sim {

/// The indirect light of a point: G(k) per frequency (1/mm^2, relative to the source's
/// intensity), or, scaled to a pixel (IndirectField::ratio), R(k) relative to its direct return.
struct IndirectRatio {
  std::array<std::complex<double>, kMaxFrequencies> phasor{};  ///< G(k) or R(k) per frequency
  double light = 0;  ///< the same for the received (unmodulated) light, without the phase
};

class IndirectField {
 public:
  struct Request {
    const Raycaster* raycaster = nullptr;
    const camera::PinholeCamera* camera = nullptr;
    Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
    Eigen::AlignedBox2i roi;       ///< pixels, inclusive
    std::vector<double> k_per_mm;  ///< per frequency, 4 pi f / c
    bool material_optics = false;  ///< diffuse albedo of MaterialOptics for P1
    MultipathParams params;
    std::uint64_t seed = 1;
  };
  static IndirectField estimate(const Request& request);

  /// G at pixel (x, y) on object `object` whose surface faces `normal` (world, towards the
  /// camera): bilinear among the surrounding grid points on that object facing within
  /// acos(kSameFacing) = 14 deg of it; where none does, estimated at the pixel's own centre ray (a
  /// thin or curved object's pixels between grid points), zero when that ray misses the object.
  IndirectRatio at(int x, int y, int object, const Eigen::Vector3f& normal) const;
  /// R of a pixel whose direct return has `amplitude` and whose diffusely reflecting
  /// sub-samples give `indirect_gain` (MixedImage::indirect_gain) under G = `g`.
  static IndirectRatio ratio(IndirectRatio g, double indirect_gain, double amplitude);

 private:
  struct Node {
    int object = -1;
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< towards the camera, world
    IndirectRatio ratio;
  };
  /// The grid point (or a pixel's own estimate) on the centre ray of pixel (x, y).
  static Node centre_node(const Request& q, int x, int y);
  const Node& node(int i, int j) const { return nodes_[static_cast<std::size_t>(j * nx_ + i)]; }
  int nx_ = 0, ny_ = 0, frequencies_ = 0, step_ = 1;
  std::vector<int> xs_, ys_;  ///< pixel positions of the grid columns and rows
  std::vector<Node> nodes_;
  Request request_;  ///< for the estimates at pixels (the raycaster posed as for the grid)
};

}  // namespace tofnav::sim
