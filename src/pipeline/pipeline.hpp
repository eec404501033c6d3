#pragma once
// One frame through the whole tracking chain:
//
//   depth -> organised cloud -> DRF tracker (pelvic DRF, pointer, other marker tools)
//         -> instrument tracker (markerless impactor) -> impactor_to_reference
//
// with per-stage timings. The result is one timestamped, status-carrying FrameResult that every
// consumer (the session journal, `tofnav track`'s JSON lines, later the OpenIGTLink server and
// the browser view) receives through the same ResultSink interface.
//
//   pipeline::Pipeline p(source->info(), config);
//   auto r = p.process(frame);          // FrameResult
//   sink.consume(r);

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "core/result.hpp"
#include "core/track_status.hpp"
#include "drf/anchor_check.hpp"
#include "drf/marker_geometry.hpp"
#include "drf/tracker.hpp"
#include "pipeline/acquisition_gate.hpp"
#include "pipeline/detection_worker.hpp"
#include "pose/tracker.hpp"
#include "segment/voxel_background.hpp"
#include "sensor/frame_source.hpp"

namespace tofnav::pipeline {

struct StageTimes {
  double cloud_ms = 0;       ///< back-projection
  double drf_ms = 0;         ///< marker tools
  double pose_ms = 0;        ///< markerless instrument
  double background_ms = 0;  ///< foreground mask + learning the background
  double total_ms = 0;
};

/// A marker-tracked tool (the reference DRF, the pointer, ...) in one frame.
struct ToolPose {
  std::string name;
  TrackStatus status = TrackStatus::lost;
  Eigen::Isometry3d to_camera = Eigen::Isometry3d::Identity();  ///< filtered
  int markers_used = 0;
  double fre_mm = 0;
  drf::Matrix6d covariance = drf::Matrix6d::Zero();  ///< of to_camera, [dp; dtheta] (left)
};

struct FrameResult {
  int index = 0;
  double t_ms = 0;  ///< capture time of the frame
  // The reference (pelvic DRF).
  TrackStatus reference_status = TrackStatus::lost;
  Eigen::Isometry3d reference_to_camera = Eigen::Isometry3d::Identity();
  drf::Matrix6d reference_covariance = drf::Matrix6d::Zero();  ///< [dp; dtheta] (left)
  double reference_fre_mm = 0;
  int reference_markers = 0;
  std::vector<ToolPose> tools;  ///< every marker tool, reference included, in config order
  /// Whether the reference DRF still sits where it sat on the bone (drf::AnchorCheck), in frames
  /// whose reference is tracked; state `moved` in the frame a knock is confirmed.
  std::optional<drf::AnchorResult> drf_anchor;
  // The markerless instrument (impactor), when one is configured.
  bool has_instrument = false;
  pose::PoseResult instrument;
  /// Impactor model -> reference, when both poses are `tracking` in this frame.
  std::optional<Eigen::Isometry3d> impactor_to_reference;
  /// The instrument search was restricted to what the reference-frame background does not
  /// explain (see BackgroundConfig); false before the background is learnt or while the
  /// reference is not tracked.
  bool foreground_used = false;
  /// Share of the instrument pose's supported surface points that lie on foreground (when
  /// computed); a pose resting on static background is downgraded to `unverified`.
  std::optional<double> instrument_foreground_share;
  /// Depth evidence of the instrument pose turned end over end (180 deg about an axis across
  /// its symmetry axis) / that of the pose itself (pose::check_flip), when computed. Near or
  /// above 1 the view cannot tell the ends apart (the shaft alone in view).
  std::optional<double> instrument_flip_ratio;
  /// The instrument pose is `tracking` and the previous frame's pose confirms it
  /// (AcquisitionConfig's confirmation): what a navigation display may show as current.
  bool instrument_confirmed = false;
  /// Angle of the instrument axis (reference frame) from the last accepted one, when gated.
  std::optional<double> instrument_axis_step_deg;
  StageTimes times;
  int valid_points = 0;
  /// The source's ground truth of this frame, passed through for evaluation.
  std::optional<sensor::FrameTruth> truth;

  const ToolPose* tool(const std::string& name) const;
};

/// Everything that consumes results: journal, JSON lines, network, viewer.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  virtual void consume(const FrameResult& result) = 0;
  /// A frame that could not be read or processed (the stream goes on).
  virtual void frame_error(int /*index*/, const std::string& /*message*/) {}
};

/// The static scene (anatomy, drapes, table), learnt as voxels in the reference (DRF) frame
/// from every frame in which the reference is tracked, so that it holds for a fixed and for a
/// handheld camera. The instrument is searched only where the scene is not static background,
/// and a pose whose support lies mostly on static background (the cup "found" in the pelvis or
/// the drapes) is not accepted. The pixels around a tracked instrument are not learnt. Once the
/// background is learnt, no detection from scratch runs while the reference is not tracked
/// (there is no foreground then, and no reading could be shown); tracking goes on.
struct BackgroundConfig {
  bool enabled = true;
  segment::VoxelBackgroundParams voxels{10.0, 5, 0.6, 2};
  int learn_every = 2;               ///< learn every n-th frame with the reference tracked
  int min_learnt = 12;               ///< learnt frames before the mask is used
  double instrument_margin_mm = 20;  ///< around a tracked instrument nothing is learnt
  /// Nor where the tracker last verified the instrument (in the reference frame; not a weak
  /// acquisition) up to this long after: a still instrument that a check here refused is not
  /// learnt as static scene meanwhile (learnt, it could not be found until it moved).
  double instrument_hold_ms = 1000;
  /// A tracked instrument pose needs at least this share of its supported points on
  /// foreground (the cup seated in the acetabulum has its rim near background; its shaft
  /// and handle are not).
  double min_foreground_share = 0.35;
};

/// Why `config` cannot run ("background.learn_every: below 1"), naming the field.
Status validate(const BackgroundConfig& config);

struct PipelineConfig {
  std::vector<drf::MarkerGeometry> tools;  ///< marker tools; empty = no DRF stage
  std::string reference;                   ///< name of the reference DRF among `tools`
  drf::TrackerParams drf;
  bool use_color_cue = true;          ///< colour image as the DRF's second cue when present
  drf::AnchorCheckParams drf_anchor;  ///< the DRF knocked on the bone (FrameResult::drf_anchor)
  /// Markerless instrument model; null = no instrument stage.
  std::shared_ptr<const pose::Model> instrument;
  pose::TrackerParams pose;
  BackgroundConfig background;
  AcquisitionConfig acquisition;
  /// Detection from scratch on a worker thread (live sources, `tofnav serve`): no frame waits
  /// for a detection; the worker's pose is a prediction that the tracker verifies on the frame
  /// current when it arrives. Off: detection runs inside process(), so that a replay is
  /// reproducible frame by frame.
  bool detect_on_worker = false;
  /// Nice steps of the detection worker's thread below the caller's (Linux, per thread): the
  /// frames' own processing is served first and detection gets the CPU left over.
  int detection_worker_nice = 10;
};

class Pipeline {
 public:
  /// Fails when the tools are not distinguishable or the reference is not among them.
  static Result<Pipeline> create(const sensor::SourceInfo& info, PipelineConfig config);

  FrameResult process(const sensor::Frame& frame);
  const PipelineConfig& config() const { return config_; }
  const camera::Rig& rig() const { return rig_; }
  /// A detection is running on the worker (PipelineConfig::detect_on_worker).
  bool detection_running() const { return worker_ && worker_->busy(); }

 private:
  Pipeline(const sensor::SourceInfo& info, PipelineConfig config);
  void process_drf(const sensor::Frame& frame, const camera::OrganizedCloud& cloud, FrameResult& r);
  void process_instrument(const sensor::Frame& frame, const camera::OrganizedCloud& cloud,
                          FrameResult& r);
  /// The foreground mask (unless !make_mask) and the hints it gives the tracker.
  /// The check of the DRF on the bone (FrameResult::drf_anchor), after the instrument (whose
  /// pixels it leaves out).
  void check_anchor(const camera::OrganizedCloud& cloud, FrameResult& r);
  /// The pixels around this frame's instrument pose (instrument_pixels), made once per frame
  /// for both the background's learning and the DRF check.
  const Image8& instrument_mask(const FrameResult& r);
  Image8 foreground_hints(const camera::OrganizedCloud& cloud, const FrameResult& r,
                          const Eigen::Isometry3d& camera_to_reference, pose::FrameHints& hints,
                          bool make_mask) const;
  /// The tracker's pose, with the worker's detection as its prediction in worker mode; the
  /// worker's outcome taken this frame, if any.
  std::optional<DetectionFound> track_instrument(const sensor::Frame& frame,
                                                 const camera::OrganizedCloud& cloud,
                                                 const Image8& foreground, pose::FrameHints hints,
                                                 const Eigen::Isometry3d& camera_to_reference,
                                                 FrameResult& r);
  /// The pipeline's checks of the tracker's pose: foreground share, motion gate, confirmation;
  /// true when the pose is a weak acquisition.
  bool check_instrument(const sensor::Frame& frame, const camera::OrganizedCloud& cloud,
                        const Image8& foreground, bool reference,
                        const Eigen::Isometry3d& camera_to_reference, FrameResult& r);
  /// The tracked pose's share of supported points on foreground (instrument_checks.hpp).
  std::optional<double> instrument_share(const camera::OrganizedCloud& cloud,
                                         const Image8& foreground,
                                         const Eigen::Isometry3d& camera_to_reference,
                                         const FrameResult& r) const;
  void pace_detection(FrameResult& r);
  void learn_background(const camera::OrganizedCloud& cloud, const FrameResult& r,
                        const Eigen::Isometry3d& camera_to_reference, bool weak_acquisition);
  /// The pixels around where the instrument was last posed (reference frame), within
  /// BackgroundConfig::instrument_hold_ms of `t_ms`; nullopt beyond it or without one.
  std::optional<Image8> held_instrument_pixels(double t_ms,
                                               const Eigen::Isometry3d& camera_to_reference) const;
  /// Worker mode: a frame whose instrument is not known yet (its detection is pending) is not
  /// learnt, or a still instrument would be learnt as static scene before it is ever found;
  /// a frame the worker found empty is learnt when its outcome arrives. One heavy step per
  /// frame beside the tracking (a detection job's mask, or one learnt frame: the found-empty
  /// one first, then the cadence's), so no frame pays for two.
  void learn_background_worker(const camera::OrganizedCloud& cloud, const FrameResult& r,
                               const Eigen::Isometry3d& camera_to_reference, bool weak_acquisition,
                               bool reference, std::optional<DetectionFound>& found);
  camera::Rig rig_;
  camera::RayTable rays_;
  camera::OrganizedCloud cloud_;  ///< the frame's, its memory reused from frame to frame
  PipelineConfig config_;
  std::unique_ptr<drf::DrfTracker> drf_;
  drf::AnchorCheck anchor_;  ///< the reference DRF on the bone
  std::unique_ptr<pose::InstrumentTracker> instrument_;
  std::optional<Image8> instrument_mask_;  ///< this frame's instrument_mask, once made
  std::unique_ptr<segment::ReferenceVoxelBackground> background_;
  std::unique_ptr<DetectionWorker> worker_;  ///< with PipelineConfig::detect_on_worker
  bool instrument_was_tracking_ = false;     ///< the previous frame's pose was `tracking`
  int reference_frames_ = 0;    ///< frames with the reference tracked (learning cadence)
  bool job_submitted_ = false;  ///< worker mode: this frame handed a detection job over
  bool learn_due_ = false;      ///< worker mode: the cadence's learning waits for a free frame
  std::optional<DetectionFound> deferred_empty_;  ///< worker mode: found empty, to be learnt
  /// The last instrument pose the tracker verified (instrument_hold_ms), reference frame; its time.
  std::optional<Eigen::Isometry3d> held_model_to_reference_;
  double held_t_ms_ = 0;
  int detection_cooldown_ = 0;   ///< frames until detection from scratch may run again
  int failed_detections_ = 0;    ///< detections in a row that found nothing to track
  AcquisitionGate acquisition_;  ///< motion gate and confirmation over frames
};

/// Row-major 16 numbers of a pose (the JSON convention of the recording format).
std::vector<double> row_major(const Eigen::Isometry3d& pose);

}  // namespace tofnav::pipeline
