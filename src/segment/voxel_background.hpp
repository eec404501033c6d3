#pragma once
// Background for a moving camera, held in the reference (DRF) frame: a voxel occupancy grid of
// the static scene (anatomy, drapes, table). Every learnt frame counts, per voxel, how often
// it was seen (in view and not hidden behind nearer surface) and how often it held measured
// surface. Voxels hit in most of the frames that saw them are static background; points that
// fall into them (or their neighbours) are discarded wherever the camera goes.

#include <cstddef>
#include <cstdint>
#include <unordered_map>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "core/image.hpp"
#include "core/result.hpp"

namespace tofnav::segment {

/// Pixels x0 <= x < x1, y0 <= y < y1.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

struct VoxelBackgroundParams {
  double voxel_mm = 10.0;      ///< edge of a voxel
  int min_hits = 5;            ///< frames with surface in the voxel before it counts
  double min_hit_ratio = 0.6;  ///< hits / times seen for a static voxel
  int stride_px = 1;           ///< learn from every n-th pixel in x and y
  /// Learnt frames of evidence a voxel keeps: when its seen count reaches this, its hit and
  /// seen counts are halved (the static share holds, old evidence fades), 2 ... 65535.
  int count_window = 1024;
  /// Learnt frames without a hit after which a voxel that is not background is dropped.
  int evict_after = 512;
  /// Voxels held at most: beyond it, voxels that are not background are dropped, the longest
  /// unhit first, down to 7/8 of it (background voxels are bounded by the scene's surface).
  std::size_t max_voxels = std::size_t(1) << 18;
  /// Learnt frames that make the initial background: a voxel first hit after them needs
  /// `later_min_hits` instead of `min_hits`.
  int start_frames = 12;
  /// What appears later and stays still (an instrument held in the cup while its detection
  /// fails) is static scene after this many hits, not within min_hits (a third of a second).
  int later_min_hits = 15;
};

/// Why `params` cannot run ("min_hits: below 1"), naming the field.
Status validate(const VoxelBackgroundParams& params);

class ReferenceVoxelBackground {
 public:
  explicit ReferenceVoxelBackground(VoxelBackgroundParams params = {}) : params_(params) {}

  /// Adds one frame. `camera_to_reference`: pose of the camera in the reference frame (the
  /// inverse of reference_to_camera). `exclude`: pixels not to learn (the tracked instrument).
  void learn(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
             const Eigen::Isometry3d& camera_to_reference, const Image8* exclude = nullptr);

  /// 255 where a valid point is not explained by the static background; with `box`, only the
  /// pixels inside it are looked at (0 outside).
  Image8 foreground(const camera::OrganizedCloud& cloud,
                    const Eigen::Isometry3d& camera_to_reference,
                    const PixelBox* box = nullptr) const;

  std::size_t voxel_count() const { return voxels_.size(); }
  std::size_t background_voxel_count() const;
  int frames_learnt() const { return frames_; }

 private:
  struct Voxel {
    std::uint16_t hits = 0, seen = 0;
    std::int32_t last_hit_frame = -1;
    bool background = false;  ///< static: hit in enough of the frames that saw it
    bool later = false;       ///< first hit after the start frames (later_min_hits)
  };
  std::int64_t key(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center(std::int64_t key) const;
  bool is_background(const Voxel& v) const;
  /// The voxels holding measured surface in this frame: hit once per frame.
  void count_hits(const camera::OrganizedCloud& cloud, const Eigen::Isometry3d& camera_to_reference,
                  const Image8* exclude);
  /// Every voxel: seen when hit or in view with surface clearly behind it; dropped when not
  /// background and unhit for evict_after learnt frames.
  void count_seen(const camera::OrganizedCloud& cloud, const camera::PinholeCamera& camera,
                  const Eigen::Isometry3d& reference_to_camera, const Image8* exclude);
  /// One more frame saw the voxel (halving both counts at the window), its cover follows.
  void add_seen(std::int64_t key, Voxel& v);
  /// Drops voxels that are not background, the longest unhit first, beyond max_voxels.
  void enforce_cap();
  /// After a voxel's counts changed: when it became static (or stopped being), its 3 x 3 x 3
  /// neighbourhood's cover counts follow.
  void update_cover(std::int64_t key, Voxel& v);

  VoxelBackgroundParams params_;
  std::unordered_map<std::int64_t, Voxel> voxels_;
  int frames_ = 0;
  /// Per voxel, how many static voxels have it in their 3 x 3 x 3 neighbourhood (only voxels
  /// with a count): the static background dilated by one voxel, kept up to date as it is
  /// learnt instead of rebuilt for every mask.
  std::unordered_map<std::int64_t, std::uint32_t> cover_;
};

}  // namespace tofnav::segment
