#pragma once
// Orients a mesh's triangles outward whatever the file says. Faces are grouped into patches
// wound consistently across their shared edges (mixed winding is made consistent there); each
// patch then votes on its side:
// - a closed patch by ray parity: from just in front of sampled faces, rays in random
//   directions cross the mesh an odd number of times when that front is inside the solid
//   (majority of the rays); where the vote is close, the sign of the patch's enclosed volume;
// - an open patch (a cup shell, a scan) by the side it is seen from: the side from which more
//   rays escape the whole mesh is the outside; a patch seen as well from both sides (a flat
//   sheet) keeps the file's majority winding and is counted ambiguous.

#include <cstddef>
#include <cstdint>

#include "geometry/mesh.hpp"

namespace tofnav::model {

struct OrientationParams {
  int samples_per_patch = 48;     ///< faces of a patch that vote (spread by area)
  int parity_rays = 5;            ///< closed patch: rays per sampled face, majority
  int visibility_rays = 16;       ///< open patch: rays per side of a sampled face
  double close_vote_share = 0.2;  ///< closed patch: a parity vote within this share -> volume sign
  double ambiguous_share = 0.1;   ///< open patch: sides within this share of escapes: ambiguous
  double weld_frac = 1e-8;        ///< vertices this close (x diagonal) are one: float noise
  double offset_frac = 1e-5;      ///< ray origins this x diagonal in front of (behind) a face
  std::uint64_t seed = 7;         ///< same seed, same result
};

struct OrientationReport {
  std::size_t faces = 0;
  std::size_t reversed = 0;  ///< faces whose winding was reversed
  int closed_patches = 0, open_patches = 0;
  int ambiguous_patches = 0;  ///< open patches seen as well from both sides: left as the file
  int volume_decided = 0;     ///< closed patches whose parity vote was close: volume sign used
  double closed_volume = 0;   ///< enclosed by the closed patches after orientation, unit^3
};

/// Reverses the faces that point inward, in place. The mesh must be clean: indices in range,
/// finite vertices, no zero-area face. Vertex normals, if any, are left as they are. A reversed
/// face is written from its smallest vertex index on.
OrientationReport orient_outward(geometry::Mesh& mesh, const OrientationParams& params = {});

}  // namespace tofnav::model
