#include "net/igtl_image_pairing.hpp"

#include <cmath>

namespace tofnav::net {
namespace {

/// Drops the images of `queue` before position `end` and returns the one at `end`.
IgtlImage take_at(std::deque<IgtlImage>& queue, std::size_t end, std::size_t& dropped) {
  dropped += end;
  IgtlImage out = std::move(queue[end]);
  queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(end) + 1);
  return out;
}

}  // namespace

std::optional<IgtlImagePair> IgtlImagePairer::add(IgtlImage image, bool is_depth) {
  const double t = igtl_timestamp_s(image.timestamp);
  if (!params_.with_amplitude) {
    if (!is_depth) return std::nullopt;  // not asked for
    return IgtlImagePair{std::move(image), std::nullopt, t};
  }
  std::deque<IgtlImage>& others = is_depth ? amplitude_ : depth_;
  for (std::size_t i = 0; i < others.size(); ++i) {
    if (std::abs(igtl_timestamp_s(others[i].timestamp) - t) > params_.tolerance_s) continue;
    IgtlImage partner = take_at(others, i, dropped_);
    std::deque<IgtlImage>& mine = is_depth ? depth_ : amplitude_;
    // Own images waiting from before this one can no longer be paired in order.
    dropped_ += mine.size();
    mine.clear();
    if (is_depth) return IgtlImagePair{std::move(image), std::move(partner), t};
    const double depth_t = igtl_timestamp_s(partner.timestamp);
    return IgtlImagePair{std::move(partner), std::move(image), depth_t};
  }
  std::deque<IgtlImage>& mine = is_depth ? depth_ : amplitude_;
  mine.push_back(std::move(image));
  while (mine.size() > params_.max_pending) {
    mine.pop_front();
    ++dropped_;
  }
  return std::nullopt;
}

void IgtlImagePairer::clear() {
  dropped_ += depth_.size() + amplitude_.size();
  depth_.clear();
  amplitude_.clear();
}

}  // namespace tofnav::net
