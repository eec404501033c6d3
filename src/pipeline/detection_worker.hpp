#pragma once
// Detection from scratch on a worker thread, for live sources: it takes a few hundred ms on a
// frame without the instrument, ten frame periods of a 30 fps sensor. The pipeline hands the
// worker a copy of the frame's cloud and goes on tracking every frame; a pose the worker finds
// is only a prediction for the frame current when it is taken: the pipeline's own tracker
// verifies it there (ICP from it and the tracker's checks) before anything is shown.
//
//   worker.submit(job);          // when the tracker has nothing to track; ignored while busy
//   if (auto found = worker.take()) hints.predicted_model_to_camera = found->model_to_camera;

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "camera/cloud.hpp"
#include "camera/pinhole.hpp"
#include "pose/tracker.hpp"

namespace tofnav::pipeline {

struct DetectionJob {
  int frame_index = 0;
  double t_ms = 0;
  camera::OrganizedCloud cloud;
  std::vector<std::uint8_t> foreground;  ///< empty = no segmentation
  bool foreground_only = false;
  /// The camera's pose in the reference frame on that frame, when the reference was tracked.
  std::optional<Eigen::Isometry3d> camera_to_reference;
};

struct DetectionFound {
  int frame_index = 0;  ///< the frame the detection ran on
  double t_ms = 0;
  bool found = false;  ///< a verified pose on that frame
  Eigen::Isometry3d model_to_camera = Eigen::Isometry3d::Identity();
  double score = 0;
  double ms = 0;  ///< time the detection took
  /// Without a pose: the frame's cloud and camera pose (when the reference was tracked), a
  /// frame known to hold no instrument, for the background to learn.
  camera::OrganizedCloud cloud;
  std::optional<Eigen::Isometry3d> camera_to_reference;
};

class DetectionWorker {
 public:
  /// `nice`: the worker thread's nice value relative to the caller's (Linux; 0 = as the caller).
  DetectionWorker(std::shared_ptr<const pose::Model> model, const pose::TrackerParams& params,
                  const camera::PinholeCamera& depth_camera, int nice = 0);
  ~DetectionWorker();
  DetectionWorker(const DetectionWorker&) = delete;
  DetectionWorker& operator=(const DetectionWorker&) = delete;

  /// Starts a detection on `job` unless one is running or its result not yet taken; true
  /// when started.
  bool submit(DetectionJob job);
  /// The finished detection's outcome, once; nullopt while running or idle.
  std::optional<DetectionFound> take();
  bool busy() const;

 private:
  void run();

  pose::InstrumentTracker tracker_;
  camera::PinholeCamera camera_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<DetectionJob> job_;
  std::optional<DetectionFound> done_;
  bool running_ = false, quit_ = false;
  std::thread thread_;
};

}  // namespace tofnav::pipeline
