#pragma once
// Multipath interference, one diffuse bounce: light of the camera's source lit surface point
// P1, P1 reflected it diffusely to P2, and P2 to the pixel that sees P2. Per point P2 the
// indirect return relative to the direct one is, with cosine-weighted directions from P2
// (Monte Carlo over the hemisphere; Fuchs 2010, Jimenez et al. 2014 for the light transport):
//   R(k) = 1/N sum_i V_i rho_1 cos(theta_1) d_2^2 / (d_1^2 cos(theta_2)) exp(j k e_i),
//   e_i = (d_1 + |P1 - P2| - d_2) / 2 (the extra distance of the path),
// V_i = P1 seen by the source, theta_1 = incidence of the source at P1, theta_2 at P2.
// The pixel then measures P_k = direct (1 + R(k)) at each modulation frequency.
// Estimated on a coarse grid of centre rays and interpolated among grid points on the same
// object (the ratio, not the return, is interpolated: it is smooth where the albedo is not).

#include <array>
#include <complex>
#include <vector>

#include <Eigen/Geometry>

#include "camera/pinhole.hpp"
#include "sim/artefacts.hpp"
#include "sim/phase_unwrap.hpp"
#include "sim/raycaster.hpp"

namespace tofnav::sim {

/// The indirect return of a point relative to its direct return.
struct IndirectRatio {
  std::array<std::complex<double>, kMaxFrequencies> phasor{};  ///< R(k) per frequency
  double light = 0;  ///< received (unmodulated) light ratio, sum without the phase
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

  /// The ratio at pixel (x, y) on object `object` (bilinear among the surrounding grid points
  /// on that object); zero where none is.
  IndirectRatio at(int x, int y, int object) const;

 private:
  struct Node {
    int object = -1;
    IndirectRatio ratio;
  };
  const Node& node(int i, int j) const { return nodes_[static_cast<std::size_t>(j * nx_ + i)]; }
  int nx_ = 0, ny_ = 0, frequencies_ = 0, step_ = 1;
  std::vector<int> xs_, ys_;  ///< pixel positions of the grid columns and rows
  std::vector<Node> nodes_;
};

}  // namespace tofnav::sim
