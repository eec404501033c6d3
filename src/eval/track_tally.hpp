#pragma once
// What `tofnav track --report` and every `tofnav eval` job measure over a run of the pipeline
// against the frames' ground truth: the impactor's poses scored by pose::PoseEvaluation
// (recognition, false poses, axis and centre errors, time), each marker tool's filtered pose
// errors (drf::pose_error), and, when asked, per frame the inputs of that scoring, so that the
// frames of several runs (the seeds of one setting) can be scored together by the same code.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/stats.hpp"
#include "core/track_status.hpp"
#include "pipeline/pipeline.hpp"
#include "pose/evaluation.hpp"
#include "sensor/frame.hpp"

namespace tofnav::eval {

/// Rotation and translation errors of one marker tool's `tracking` poses against the truth.
struct ToolErrors {
  int frames_with_truth = 0, tracking = 0;
  ErrorAccumulator rotation_deg, translation_mm;  ///< exact up to their cap (16384 values)
};

/// One frame's input to pose::PoseEvaluation::add.
struct FrameScore {
  int index = 0;
  TrackStatus status = TrackStatus::lost;
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();  ///< impactor -> camera
  std::optional<Eigen::Isometry3d> truth;                      ///< impactor -> camera
  double visible_fraction = 0;
  double ms = 0;  ///< the tracker's time for the frame
};

/// Adds the frames' scores to an evaluation (the same calls the tally made).
void add_scores(const std::vector<FrameScore>& scores, pose::PoseEvaluation& evaluation);

/// Everything a run over a recording gathered for the report.
struct TrackTally {
  pose::PoseEvaluation evaluation;
  /// Every frame's score, kept only with keep_scores (the eval jobs, whose seeds are scored
  /// together); `track` needs only the evaluation and keeps none (memory flat in long runs).
  bool keep_scores = false;
  std::vector<FrameScore> scores;
  std::map<std::string, ToolErrors> tool_errors;
  bool any_truth = false;
  int frames = 0, damaged = 0;
};

/// The ground-truth object of a marker tool: its own name, else the simulator's ("drf" for the
/// reference, "femoral_drf" for "femoral-drf").
const sensor::ObjectTruth* tool_truth(const sensor::FrameTruth& truth, const std::string& tool,
                                      bool is_reference);

/// Adds one processed frame against its truth (when it has one); `reference` names the DRF.
void tally_frame(const std::string& reference, const sensor::Frame& frame,
                 const pipeline::FrameResult& result, TrackTally& tally);

}  // namespace tofnav::eval
