#pragma once
// The slide search (TrackerParams::slide_search), on noisy frames with a symmetric model: ICP
// does not pay for model points it moves into free space, so a long, thin, symmetric model
// slides along its axis until its cup rests on whatever noisy depth suits it. The
// verification's evidence (Verification::rank) is evaluated at axial offsets; the best, when
// it beats the pose by slide_min_gain, is refined with the axial position locked and taken
// when it still beats the pose with its anchor seen.

#include <optional>

#include "pose/track_frame.hpp"

namespace tofnav::pose {

/// The pose `c` at a better axial position, refined (`quick`: the candidates' short ICP), with
/// its verification; none when there is none.
std::optional<PoseCandidate> slide(const TrackFrame& frame, const PoseCandidate& c, bool quick);

}  // namespace tofnav::pose
