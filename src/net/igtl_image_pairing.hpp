#pragma once
// Depth and amplitude IMAGE messages -> frames. The two streams are separate messages; an
// amplitude belongs to the depth image of the same timestamp (within a tolerance), whichever
// arrives first. An image whose partner does not come is dropped, never paired with a neighbour.

#include <cstddef>
#include <deque>
#include <optional>

#include "net/igtl_image.hpp"

namespace tofnav::net {

struct IgtlImagePair {
  IgtlImage depth;
  std::optional<IgtlImage> amplitude;  ///< when the stream has one
  double timestamp_s = 0;              ///< the depth image's
};

struct IgtlPairingParams {
  bool with_amplitude = false;  ///< false: every depth image is a frame at once
  double tolerance_s = 0.0005;  ///< timestamps this close are one frame, s
  std::size_t max_pending = 8;  ///< unpaired images kept per stream (older ones dropped)
};

class IgtlImagePairer {
 public:
  explicit IgtlImagePairer(IgtlPairingParams params) : params_(params) {}

  /// Adds a depth (`is_depth`) or amplitude image; the frame it completes, if any. Unpaired
  /// images older than a completed frame are dropped (counted in dropped()).
  std::optional<IgtlImagePair> add(IgtlImage image, bool is_depth);
  /// Forgets every unpaired image (after a disconnect), counting them as dropped.
  void clear();
  /// Images dropped without a partner so far.
  std::size_t dropped() const { return dropped_; }

 private:
  IgtlPairingParams params_;
  std::deque<IgtlImage> depth_, amplitude_;
  std::size_t dropped_ = 0;
};

}  // namespace tofnav::net
