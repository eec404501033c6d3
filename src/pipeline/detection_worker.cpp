#include "pipeline/detection_worker.hpp"

#include <algorithm>
#include <cerrno>

#include <sys/resource.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <utility>

namespace tofnav::pipeline {

DetectionWorker::DetectionWorker(std::shared_ptr<const pose::Model> model,
                                 const pose::TrackerParams& params,
                                 const camera::PinholeCamera& depth_camera, int nice)
    : tracker_(std::move(model), params), camera_(depth_camera) {
  // Linux nice values are per thread: this one alone yields to the frames' processing, by
  // `nice` steps below the thread that made it (whatever that thread's own nice value is).
  errno = 0;
  const int base = getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()));
  const int target = errno == 0 ? std::clamp(base + nice, -20, 19) : nice;
  thread_ = std::thread([this, nice, target] {
    if (nice != 0) setpriority(PRIO_PROCESS, static_cast<id_t>(::gettid()), target);
    // The detection's parallel loops run on this thread alone: TBB's own worker threads are not
    // niced, and in the shared arena the frame thread's loops would queue behind detection's.
    tbb::task_arena alone(1);
    alone.execute([this] { run(); });
  });
}

DetectionWorker::~DetectionWorker() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool DetectionWorker::submit(DetectionJob job) {
  {
    std::lock_guard lock(mutex_);
    if (running_ || job_ || done_) return false;
    job_ = std::move(job);
  }
  wake_.notify_all();
  return true;
}

std::optional<DetectionFound> DetectionWorker::take() {
  std::lock_guard lock(mutex_);
  std::optional<DetectionFound> out = std::move(done_);
  done_.reset();
  return out;
}

bool DetectionWorker::busy() const {
  std::lock_guard lock(mutex_);
  return running_ || job_.has_value();
}

void DetectionWorker::run() {
  for (;;) {
    DetectionJob job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return quit_ || job_.has_value(); });
      if (quit_) return;
      job = std::move(*job_);
      job_.reset();
      running_ = true;
    }
    // Each job is a frame of its own, far from the last: nothing is carried over from the
    // previous one (no prediction, no depth averaged over time).
    tracker_.reset();
    pose::FrameHints hints;
    if (!job.foreground.empty()) hints.foreground = &job.foreground;
    hints.foreground_only = job.foreground_only;
    const pose::PoseResult r = tracker_.process(job.cloud, camera_, job.t_ms, hints);
    DetectionFound found;
    found.frame_index = job.frame_index;
    found.t_ms = job.t_ms;
    found.found = r.status == TrackStatus::tracking;
    found.model_to_camera = r.model_to_camera;
    found.score = r.score;
    found.ms = r.ms;
    if (!found.found) {
      found.cloud = std::move(job.cloud);
      found.camera_to_reference = job.camera_to_reference;
    }
    std::lock_guard lock(mutex_);
    running_ = false;
    done_ = found;
  }
}

}  // namespace tofnav::pipeline
