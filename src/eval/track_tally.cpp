#include "eval/track_tally.hpp"

#include "drf/pose_error.hpp"

namespace tofnav::eval {

void add_scores(const std::vector<FrameScore>& scores, pose::PoseEvaluation& evaluation) {
  for (const FrameScore& s : scores)
    evaluation.add(s.status, s.estimate, s.truth ? &*s.truth : nullptr, s.visible_fraction, s.ms);
}

const sensor::ObjectTruth* tool_truth(const sensor::FrameTruth& truth, const std::string& tool,
                                      bool is_reference) {
  std::string underscored = tool;
  for (char& c : underscored)
    if (c == '-') c = '_';
  for (const std::string& name :
       {tool, underscored, is_reference ? std::string("drf") : std::string()}) {
    if (name.empty()) continue;
    if (auto it = truth.objects.find(name); it != truth.objects.end()) return &it->second;
  }
  return nullptr;
}

namespace {

void tally_tools(const std::string& reference, const sensor::FrameTruth& truth,
                 const pipeline::FrameResult& f, TrackTally& tally) {
  for (const pipeline::ToolPose& t : f.tools) {
    const sensor::ObjectTruth* tt = tool_truth(truth, t.name, t.name == reference);
    if (!tt) continue;
    ToolErrors& e = tally.tool_errors[t.name];
    ++e.frames_with_truth;
    if (t.status != TrackStatus::tracking) continue;
    ++e.tracking;
    const drf::PoseError err = drf::pose_error(t.to_camera, tt->to_camera);
    e.rotation_deg.add(err.rotation_deg);
    e.translation_mm.add(err.translation_mm);
  }
}

}  // namespace

void tally_frame(const std::string& reference, const sensor::Frame& frame,
                 const pipeline::FrameResult& f, TrackTally& tally) {
  const pose::PoseResult& r = f.instrument;
  FrameScore score;
  score.index = frame.index;
  score.status = r.status;
  score.estimate = r.model_to_camera;
  score.ms = r.ms;
  if (frame.truth) {
    if (auto it = frame.truth->objects.find("impactor"); it != frame.truth->objects.end()) {
      score.truth = it->second.to_camera;
      score.visible_fraction = it->second.visible_fraction;
      tally.any_truth = true;
    }
    tally_tools(reference, *frame.truth, f, tally);
  }
  tally.evaluation.add(score.status, score.estimate, score.truth ? &*score.truth : nullptr,
                       score.visible_fraction, score.ms);
  if (tally.keep_scores) tally.scores.push_back(std::move(score));
}

}  // namespace tofnav::eval
