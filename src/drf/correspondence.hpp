#pragma once
// Which measured marker centres belong to which tool: an interpretation tree (Grimson &
// Lozano-Perez 1987) over the model markers, each assigned a measured centre or "not seen",
// pruned by pairwise distance consistency; every complete assignment with >= 3 markers is fitted
// (marker_pose.hpp) and kept only when its residuals are plausible under the centre
// uncertainties (chi-square, 3n - 6 dof). Among the plausible assignments with the most
// markers, two that disagree on the pose make the tool "ambiguous": not found is preferred to a
// wrong correspondence. Tools are resolved greedily, best first, each centre used once.
// Proper rotations only (det +1): a mirror image of a non-planar tool fails the residual test.
//
// Three markers are weak evidence: any three clutter blobs form some triangle, and one in a
// few thousand matches a tool's triangle within the noise -- two markers of one tool and a
// stray reflection too. A three-marker match is therefore accepted only when it agrees with a
// prior pose (the tracker's prediction: acquisition needs four markers, tracking goes on with
// three), or, when enabled, when at most `max_unexplained_for_three` centres are left
// unclaimed by the tools with four or more markers.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "drf/marker_geometry.hpp"
#include "drf/marker_pose.hpp"
#include "drf/measured_marker.hpp"

namespace tofnav::drf {

struct MatchParams {
  /// A measured pair matches a model pair when the distances differ by less than this many
  /// standard deviations of the measured distance (from the two centre covariances) ...
  double distance_sigma_gate = 4.0;
  double min_distance_tolerance = 0.75;  ///< ... but never less than this, mm
  double max_distance_tolerance = 4.0;   ///< ... nor more, mm
  double model_sigma = 0.1;              ///< model centre uncertainty (manufacturing), mm
  /// An assignment is plausible when chi2 <= chi-square quantile(probability, 3n - 6).
  double fre_gate_probability = 0.9999;
  /// and its FRE is at most this, mm: a sanity bound only, the chi-square test is the real one
  /// (centres known to a few mm along the viewing ray give FREs of several mm).
  double max_fre = 10.0;
  int min_markers = 3;
  /// Two plausible assignments are the same pose when within these (else: ambiguous).
  double same_pose_translation = 2.0;  ///< mm
  double same_pose_rotation_deg = 2.0;
  int max_hypotheses = 50000;  ///< interpretation-tree leaves per tool; beyond: not found
  /// Without a prior, a 3-marker match needs at most this many unclaimed centres in view;
  /// 0 (default) never accepts three markers without a prior. 3 accepts a lone triangle, which
  /// is wrong when two markers of one tool and a stray reflection happen to form another tool's.
  int max_unexplained_for_three = 0;
  /// A match agrees with a prior when the pose difference is within this chi-square
  /// probability (6 dof) under prior + fit covariance.
  double prior_gate_probability = 0.9999;
};

/// What the tracker expects: the predicted tool pose and its covariance ([dp; dtheta]).
struct ToolPrior {
  Eigen::Isometry3d tool_to_camera = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Identity();
};

struct ToolMatch {
  std::string name;
  bool found = false;
  std::vector<int>
      measured_index;  ///< per model marker: index into the measured centres, -1 unseen
  int markers_used = 0;
  MarkerPoseFit fit;  ///< the pose (tool -> camera), FRE, chi2, covariance
  double chi2_threshold = 0.0;
  int hypotheses = 0;       ///< plausible assignments seen (for diagnostics)
  bool prior_used = false;  ///< accepted with 3 markers because it agreed with the prior
  std::string reason;       ///< why not found ("", "fewer than 3 markers", "ambiguous", ...)
};

struct MatchResult {
  std::vector<ToolMatch> tools;  ///< same order as the geometries
  std::vector<int> owner;        ///< per measured centre: tool index, or -1 (spurious / unused)
};

/// `priors`: empty, or one per tool (std::nullopt where the tool has no prediction).
/// `per_tool`: empty, or one per tool: the same centres (same order, same count as
/// `measured`) placed for that tool, e.g. on its predicted plate (DrfTracker); a tool whose
/// vector is non-empty is matched against both, and the match with more markers is kept.
MatchResult match_tools(std::span<const MarkerGeometry> tools,
                        std::span<const MeasuredMarker> measured, const MatchParams& params = {},
                        std::span<const std::optional<ToolPrior>> priors = {},
                        std::span<const std::vector<MeasuredMarker>> per_tool = {});

/// One tool against the centres still free (`available[i]` true); does not resolve conflicts.
/// Three-marker assignments count only when `allow_three` or when they agree with `prior`.
ToolMatch match_tool(const MarkerGeometry& tool, std::span<const MeasuredMarker> measured,
                     const std::vector<bool>& available, const MatchParams& params,
                     const ToolPrior* prior, bool allow_three);

/// The pose difference of `fit` from `prior` as a chi-square value (6 dof).
double prior_distance(const ToolPrior& prior, const MarkerPoseFit& fit);

}  // namespace tofnav::drf
