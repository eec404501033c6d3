#include "pipeline/navigation_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "core/json_text.hpp"
#include "nav/pivot.hpp"
#include "nav/registration.hpp"

namespace tofnav::pipeline {
namespace {

using nav::Phase;

/// Why this frame's DRF pose is in doubt (the check of the DRF on the bone is `suspect`), or "".
std::string anchor_doubt(const FrameResult& r) {
  if (!r.drf_anchor || r.drf_anchor->state != drf::AnchorState::suspect) return {};
  char buf[120];
  std::snprintf(buf, sizeof buf, "the DRF may have moved on the bone (%.1f mm, %.1f deg)",
                std::max(r.drf_anchor->shift_mm, r.drf_anchor->frame_shift_mm),
                std::max(r.drf_anchor->turn_deg, r.drf_anchor->frame_turn_deg));
  return buf;
}

bool past(Phase phase, Phase than) {
  return static_cast<int>(phase) > static_cast<int>(than);
}

/// Pivot fit with one trimming round: poses whose tip lands more than 2.5x the median
/// residual (at least 1 mm) from the pivot are measurement outliers (a marker mis-measured, a
/// wrong three-marker fit); they are dropped and the rest fitted again, if enough remain.
nav::PivotCalibration trimmed_pivot(const std::vector<Eigen::Isometry3d>& poses, int min_samples) {
  nav::PivotCalibration c = nav::calibrate_pivot(poses);
  if (!c.ok) return c;
  std::vector<double> residuals;
  for (const Eigen::Isometry3d& p : poses) {
    residuals.push_back((p * c.tip_in_marker - c.pivot_in_reference).norm());
  }
  std::vector<double> sorted = residuals;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double cut = std::max(1.0, 2.5 * sorted[sorted.size() / 2]);
  std::vector<Eigen::Isometry3d> kept;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (residuals[i] <= cut) kept.push_back(poses[i]);
  }
  if (kept.size() == poses.size() || static_cast<int>(kept.size()) < min_samples ||
      kept.size() < 0.7 * poses.size()) {
    return c;
  }
  return nav::calibrate_pivot(kept);
}

}  // namespace

std::optional<nav::CupAngles> true_cup_angles(const FrameResult& result) {
  if (!result.truth) return std::nullopt;
  const auto& objects = result.truth->objects;
  const auto impactor = objects.find("impactor"), pelvis = objects.find("pelvis");
  if (impactor == objects.end() || pelvis == objects.end()) return std::nullopt;
  const Eigen::Vector3d axis =
      (pelvis->second.to_camera.inverse() * impactor->second.to_camera).linear().col(2);
  return nav::cup_angles(axis);
}

Result<NavigationRun> NavigationRun::start(const NavigationRunOptions& given) {
  NavigationRunOptions options = given;
  if (options.plan) {
    options.setup.use_pointer = false;
    // Checked before anything is journaled: a plan that cannot register is an input error.
    Result<nav::Registration> reg =
        nav::plan_registration(*options.plan, options.setup.navigation.side, options.setup.checks);
    if (!reg) return reg.take_error();
    if (!reg->valid()) {
      std::string why;
      for (const auto& f : reg->check.findings) why += (why.empty() ? "" : "; ") + f.message;
      return fail("plan: the landmarks are implausible: " + why);
    }
  }
  Result<nav::Session> session =
      options.resume
          ? nav::Session::resume(options.journal, std::nullopt, options.source_content)
          : nav::Session::create(options.journal, options.setup,
                                 nav::source_with_content(options.source, options.source_content));
  if (!session) return session.take_error();
  return NavigationRun(std::move(*session), options);
}

NavigationRun::NavigationRun(nav::Session session, const NavigationRunOptions& options)
    : session_(std::move(session)), options_(options), acquisition_(options.acquisition) {
  if (!session_.resume_point().resumed) return;
  resume_last_frame_ = session_.resume_point().last_frame;
  // Past the registration the journal holds everything the earlier stages would give.
  if (past(session_.phase(), Phase::pelvic_registration)) stage_ = Stage::navigate;
  if (session_.phase() == Phase::pelvic_registration) {
    if (Result<nav::SessionRecord> rec = session_.record()) {
      for (const nav::EventRow& e : rec->events) {
        if (e.kind == "landmark_captured") ++captures_journaled_;
        if (e.kind == "registration" || e.kind == "reregistered") captures_journaled_ = 0;
      }
    }
  }
}

bool NavigationRun::journal(const Result<std::int64_t>& r, NavigationFrameReport& report,
                            const std::string& event) {
  if (!r) {
    if (!error_) error_ = r.error();
    return false;
  }
  report.events.push_back(event);
  report.seq = *r;
  report.acks.emplace_back(*r, event.substr(0, event.find(':')));
  return true;
}

void NavigationRun::frame_error(int index, const std::string& message) {
  if (error_ || session_.phase() == Phase::report) return;
  const nlohmann::json detail = {{"message", message}};
  if (Result<std::int64_t> r = session_.note("frame_error", json_text(detail), index); !r) {
    error_ = r.error();
    stop_->store(true);
  }
}

void NavigationRun::consume(const FrameResult& r) {
  if (error_) return;
  ++frames_;
  session_.at_frame(r.index, r.t_ms);
  NavigationFrameReport report;
  report.index = r.index;
  report.t_ms = r.t_ms;
  report.result = &r;
  report.truth = true_cup_angles(r);
  if (r.drf_anchor && r.drf_anchor->state == drf::AnchorState::moved) drf_moved(r, report);
  if (stage_ == Stage::tools) tool_check(r, report);
  if (stage_ == Stage::digitise) digitise(r, report);
  if (stage_ == Stage::navigate && session_.phase() == Phase::navigation) navigate(r, report);
  report.phase = session_.phase();
  if (!registration_lost_.empty()) {
    report.registration = "invalid";
    report.registration_reason = registration_lost_;
  } else if (session_.workflow().registration()) {
    report.registration = "valid";
  }
  if (error_) {  // failed in this frame: say so now, and stop
    report.journal_error = *error_;
    stop_->store(true);
  }
  if (on_frame_) on_frame_(report);
}

void NavigationRun::tool_check(const FrameResult& r, NavigationFrameReport& report) {
  seen_reference_ = seen_reference_ || r.reference_status == TrackStatus::tracking;
  seen_impactor_ =
      seen_impactor_ || (r.has_instrument && r.instrument.status == TrackStatus::tracking);
  const ToolPose* pointer = r.tool(options_.pointer);
  const bool pointer_tracked = pointer && pointer->status == TrackStatus::tracking;
  seen_pointer_ = seen_pointer_ || pointer_tracked;
  if (options_.plan) {
    if (!(seen_reference_ && seen_impactor_)) return;
    stage_ = Stage::digitise;
    if (session_.phase() != Phase::tool_check) return;
    nav::ToolCheck check;
    check.reference = check.impactor = TrackStatus::tracking;
    journal(session_.check_tools(check), report, "tools_checked");
    return;
  }

  // Pivot: the tracked pointer poses (DRF frame) of the last pivot_window_ms; a frame where the
  // pointer is not measured is skipped, not a reason to start again (the fit's residual tells
  // whether the tip stayed in one place).
  if (!pivot_) {
    // A pose that is not finite is a pose not measured: kept in the window, it would fail
    // every fit until it leaves the window.
    const Eigen::Isometry3d pointer_to_reference =
        r.reference_to_camera.inverse() *
        (pointer ? pointer->to_camera : Eigen::Isometry3d::Identity());
    if (pointer_tracked && r.reference_status == TrackStatus::tracking &&
        pointer_to_reference.matrix().allFinite()) {
      pointer_poses_.push_back({r.t_ms, pointer_to_reference, pointer->to_camera,
                                r.reference_to_camera, pointer->covariance,
                                r.reference_covariance});
      ++pointer_poses_added_;
    }
    while (!pointer_poses_.empty() &&
           pointer_poses_.front().t_ms < r.t_ms - options_.pivot_window_ms) {
      pointer_poses_.pop_front();
    }
    if (static_cast<int>(pointer_poses_.size()) >= options_.pivot_min_samples &&
        pointer_poses_added_ % 3 == 0) {
      std::vector<Eigen::Isometry3d> window;
      for (const PointerSample& p : pointer_poses_) window.push_back(p.pointer_to_reference);
      nav::PivotCalibration c = trimmed_pivot(window, options_.pivot_min_samples);
      if (c.ok) {
        // What the filters' own uncertainty lets the residual be (over the whole window; the
        // trimmed outliers barely change the mean variance).
        std::vector<double> variances;
        for (const PointerSample& p : pointer_poses_) {
          variances.push_back(nav::tip_variance(p.pointer_to_camera, p.pointer_covariance,
                                                p.reference_to_camera, p.reference_covariance,
                                                c.tip_in_marker));
        }
        c.expected_rms = nav::expected_pivot_rms(variances);
      }
      if (c.ok && nav::pivot_rejection(c, options_.setup.max_pivot_rms).empty()) {
        pivot_ = c;
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "pivot_calibrated: rms %.2f mm (noise %.2f), %d poses, cone %.0f deg, tip "
                      "sigma %.2f mm",
                      c.rms, c.expected_rms, c.samples, nav::degrees(c.rotation_range),
                      c.tip_sigma);
        report.events.push_back(buf);
      }
    }
  }
  if (!(seen_reference_ && seen_impactor_ && seen_pointer_ && pivot_)) return;

  stage_ = Stage::digitise;
  if (session_.phase() != Phase::tool_check) return;  // resumed: journaled already
  nav::ToolCheck check;
  check.reference = TrackStatus::tracking;
  check.impactor = TrackStatus::tracking;
  check.pointer = TrackStatus::tracking;
  check.pivot = pivot_;
  if (!journal(session_.check_tools(check), report, "tools_checked")) return;
}

void NavigationRun::register_from_plan(NavigationFrameReport& report) {
  // A plan's landmarks are DRF coordinates: after the DRF moved they cannot be taken again.
  if (!registration_lost_.empty()) return;
  stage_ = Stage::navigate;
  if (session_.phase() != Phase::pelvic_registration) return;
  Result<nav::Registration> reg =
      nav::plan_registration(*options_.plan, options_.setup.navigation.side, options_.setup.checks);
  if (!reg) {
    if (!error_) error_ = "plan: " + reg.error();
    return;
  }
  Result<std::int64_t> registered = session_.register_pelvis(*reg);
  if (!registered) {
    if (!error_) error_ = "plan registration refused: " + registered.error();
    return;
  }
  report.events.push_back("registration (plan)");
  report.acks.emplace_back(*registered, "registration");
  journal(session_.start_navigation(), report, "navigation_started");
}

void NavigationRun::digitise(const FrameResult& r, NavigationFrameReport& report) {
  if (options_.plan) {
    register_from_plan(report);
    return;
  }
  const ToolPose* pointer = r.tool(options_.pointer);
  if (!pointer || !pivot_) return;
  nav::TipSample sample;
  sample.t_ms = r.t_ms;
  sample.tip = r.reference_to_camera.inverse() * (pointer->to_camera * pivot_->tip_in_marker);
  sample.variance =
      nav::tip_variance(pointer->to_camera, pointer->covariance, r.reference_to_camera,
                        r.reference_covariance, pivot_->tip_in_marker);
  sample.status =
      pointer->status == TrackStatus::tracking && r.reference_status == TrackStatus::tracking
          ? TrackStatus::tracking
          : TrackStatus::lost;
  if (!left_divot_) {
    // The tip rests in the pivot divot right after calibrating: wait until it leaves it.
    if (sample.status == TrackStatus::tracking &&
        (sample.tip - pivot_->pivot_in_reference).norm() > options_.acquisition.rearm_distance) {
      left_divot_ = true;
    }
    return;
  }
  const nav::LandmarkAcquisition::Step s = acquisition_.add(sample);
  if (s.captured) {
    const bool journaled = captures_seen_++ < captures_journaled_;
    const std::string what =
        "landmark_captured: " + std::string(nav::landmark_name(s.captured->landmark));
    if (journaled) {
      report.events.push_back(what + " (journaled before the resume)");
    } else if (session_.phase() == Phase::pelvic_registration) {
      if (!journal(session_.landmark_captured(*s.captured), report, what)) return;
    }
  }
  if (!acquisition_.complete()) return;

  Result<nav::Registration> reg = nav::make_registration(
      nav::LandmarkSource::digitised, acquisition_.landmarks(), acquisition_.captured(),
      std::nullopt, options_.setup.navigation.side, options_.setup.checks);
  if (!reg) {
    report.events.push_back("registration_failed: " + reg.error());
    acquisition_ = nav::LandmarkAcquisition(options_.acquisition);
    return;
  }
  if (session_.phase() != Phase::pelvic_registration) {
    stage_ = Stage::navigate;
    return;
  }
  Result<std::int64_t> registered = session_.register_pelvis(*reg);
  if (!registered) {
    // Refused (and journaled as such): digitise again.
    report.events.push_back("registration_refused: " + registered.error());
    acquisition_ = nav::LandmarkAcquisition(options_.acquisition);
    captures_journaled_ = captures_seen_ = 0;
    return;
  }
  report.events.push_back("registration");
  report.acks.emplace_back(*registered, "registration");
  registration_lost_.clear();
  if (!journal(session_.start_navigation(), report, "navigation_started")) return;
  stage_ = Stage::navigate;
}

void NavigationRun::navigate(const FrameResult& r, NavigationFrameReport& report) {
  nav::NavigationFrame f;
  f.frame_index = r.index;
  f.t_ms = r.t_ms;
  f.reference_status = r.reference_status;
  f.reference_t_ms = r.t_ms;
  f.impactor_status = r.has_instrument ? r.instrument.status : TrackStatus::lost;
  // A pose not yet confirmed by the frame before (a first acquisition) gives no current
  // reading (AcquisitionConfig's confirmation).
  if (f.impactor_status == TrackStatus::tracking && !r.instrument_confirmed) {
    f.impactor_status = TrackStatus::unverified;
  }
  f.impactor_t_ms = r.t_ms;
  f.impactor_to_reference = r.reference_to_camera.inverse() * r.instrument.model_to_camera;
  f.reference_doubt = anchor_doubt(r);
  if (resume_last_frame_ && r.index <= *resume_last_frame_) {
    report.display = session_.replay_navigation(f);  // journaled before the resume
    return;
  }
  ++navigation_frames_;
  nav::MeasurementExtras extras;
  extras.reference_to_camera = r.reference_to_camera;
  if (r.has_instrument) extras.impactor_to_camera = r.instrument.model_to_camera;
  if (report.truth) {
    extras.truth_inclination = report.truth->radiographic_inclination;
    extras.truth_anteversion = report.truth->radiographic_anteversion;
    recent_truth_.emplace_back(r.index, *report.truth);
    if (recent_truth_.size() > kTruthFramesKept) recent_truth_.pop_front();
  }
  const nlohmann::json timing = {
      {"cloud_ms", r.times.cloud_ms},     {"drf_ms", r.times.drf_ms},
      {"pose_ms", r.times.pose_ms},       {"total_ms", r.times.total_ms},
      {"pose_score", r.instrument.score}, {"pose_rms_mm", r.instrument.inlier_rms_mm}};
  extras.extra_json = json_text(timing);
  const auto before_commit = [&](const nav::NavigationDisplay& d) {
    if (!on_display_) return;
    NavigationFrameReport early = report;
    early.display = d;
    early.phase = session_.phase();
    on_display_(early);
  };
  Result<nav::NavigationStep> step = session_.navigate(f, extras, before_commit);
  if (!step) {
    if (!error_) error_ = step.error();
    return;
  }
  report.display = step->display;
  report.seq = step->seq;
  if (step->seq > 0) report.acks.emplace_back(step->seq, "measurement");
  // Truth counts only where the impactor is in view (visible fraction >= 0.2, as in the
  // tracking report): a current reading while it is hidden is a false one.
  double visible = 1.0;
  if (r.truth) {
    const auto it = r.truth->objects.find("impactor");
    visible = it == r.truth->objects.end() ? 0.0 : it->second.visible_fraction;
  }
  if (step->display.is_current()) {
    ++current_frames_;
    if (report.truth && visible < 0.2) ++false_current_frames_;
    if (report.truth && visible >= 0.2 && step->display.reading) {
      const nav::CupAngles& m = step->display.reading->angles;
      ri_errors_.add(std::abs(
          nav::degrees(m.radiographic_inclination - report.truth->radiographic_inclination)));
      ra_errors_.add(std::abs(
          nav::degrees(m.radiographic_anteversion - report.truth->radiographic_anteversion)));
    }
  }
}

void NavigationRun::drf_moved(const FrameResult& r, NavigationFrameReport& report) {
  const drf::AnchorResult& a = *r.drf_anchor;
  char buf[160];
  std::snprintf(buf, sizeof buf, "drf_moved: the DRF moved on the bone (%.1f mm, %.1f deg)",
                a.shift_mm, a.turn_deg);
  if (stage_ == Stage::tools) {  // nothing digitised yet: nothing to invalidate
    report.events.push_back(buf);
    return;
  }
  const nlohmann::json detail = {
      {"shift_mm", a.shift_mm}, {"turn_deg", a.turn_deg}, {"points", a.points}};
  if (!journal(session_.note("drf_moved", json_text(detail), r.index, r.t_ms), report, buf)) return;
  const bool registered = session_.workflow().registration().has_value();
  if (session_.phase() == Phase::final_record &&
      !journal(session_.reopen_navigation(), report, "navigation_reopened")) {
    return;
  }
  if (session_.phase() == Phase::navigation &&
      !journal(session_.reregister(), report, "reregistered")) {
    return;
  }
  if (registered) {
    registration_lost_ = std::string(buf + 11) + ": the registration no longer holds";
  }
  restart_digitising();
}

void NavigationRun::restart_digitising() {
  acquisition_ = nav::LandmarkAcquisition(options_.acquisition);
  captures_journaled_ = captures_seen_ = 0;
  stage_ = Stage::digitise;
  left_divot_ = true;
}

std::string NavigationRun::next_step() const {
  const auto name = [](nav::Landmark l) -> std::string {
    switch (l) {
      case nav::Landmark::asis_right:
        return "right ASIS";
      case nav::Landmark::asis_left:
        return "left ASIS";
      case nav::Landmark::pubic_tubercle_right:
        return "right pubic tubercle";
      case nav::Landmark::pubic_tubercle_left:
        return "left pubic tubercle";
      case nav::Landmark::symphysis:
        return "pubic symphysis";
    }
    return std::string(nav::landmark_name(l));
  };
  if (stage_ == Stage::tools) {
    if (!seen_reference_) return "show the pelvic DRF to the camera";
    if (!seen_impactor_) return "show the impactor to the camera";
    if (options_.setup.use_pointer && !seen_pointer_) return "show the pointer to the camera";
    if (options_.setup.use_pointer && !pivot_) {
      return "pivot the pointer tip in the divot, sweeping the shaft";
    }
    return "hold the tools in view";
  }
  if (stage_ == Stage::digitise) {
    if (options_.plan && !registration_lost_.empty()) {
      return registration_lost_ + ": the plan's landmarks cannot be used; start a new session";
    }
    if (!left_divot_) return "lift the pointer out of the pivot divot";
    const auto next = acquisition_.current();
    const std::string again = registration_lost_.empty() ? "" : "register again: ";
    if (next) {
      return again + "touch the " + name(*next) + " with the pointer tip and hold it still";
    }
    return "registering the pelvis";
  }
  if (session_.workflow().final_record()) return "the final cup orientation is recorded";
  return "bring the cup to the planned orientation";
}

std::string NavigationRun::waiting_for() const {
  if (stage_ == Stage::tools) {
    std::string missing;
    auto add = [&missing](const std::string& m) { missing += missing.empty() ? m : ", " + m; };
    if (!seen_reference_) add("the pelvic DRF was never tracked");
    if (!seen_impactor_) add("the impactor was never tracked");
    if (!seen_pointer_) add("the pointer was never tracked");
    if (!pivot_) add("no pivoting motion of the pointer calibrated its tip");
    return "tool check incomplete: " + missing;
  }
  if (stage_ == Stage::digitise) {
    std::string got;
    for (const nav::CapturedLandmark& c : acquisition_.captured()) {
      got += (got.empty() ? "" : ", ") + std::string(nav::landmark_name(c.landmark));
    }
    const auto next = acquisition_.current();
    return "pelvic registration incomplete: captured [" + got + "], waiting for " +
           (next ? std::string(nav::landmark_name(*next)) : std::string("registration")) +
           (left_divot_ ? "" : " (the pointer never left the pivot divot)");
  }
  return "";
}

Result<NavigationSummary> NavigationRun::finish() {
  if (error_) return fail("journal " + options_.journal.string() + ": " + *error_);
  NavigationSummary s;
  s.frames = frames_;
  s.journal = session_.journal_path();
  s.session_id = session_.id();
  s.resumed = session_.resume_point().resumed;
  s.navigation_frames = navigation_frames_;
  s.current_frames = current_frames_;
  s.false_current_frames = false_current_frames_;
  if (!ri_errors_.empty()) {
    s.navigation_errors = AngleErrors{ri_errors_.stats(), ra_errors_.stats()};
  }
  if (session_.phase() == Phase::navigation) {
    // Tried on a copy first: a reading the workflow refuses is not a journal that failed.
    const bool recordable = nav::Workflow(session_.workflow()).record_final().ok();
    Result<nav::FinalStep> final = session_.record_final();
    if (!final && recordable) {
      return fail("journal " + options_.journal.string() +
                  ": the final record could not be written (" + final.error() + "); session " +
                  std::to_string(session_.id()) + " stays open for --resume");
    }
    if (!final) {
      return fail("the stream ended in navigation without a current reading to record (" +
                  final.error() + "); session " + std::to_string(session_.id()) + " in " +
                  session_.journal_path().string() + " stays open for --resume");
    }
  }
  if (session_.phase() != Phase::final_record) {
    const std::string why = waiting_for();
    return fail("the stream ended in phase " + std::string(nav::to_string(session_.phase())) +
                (why.empty() ? "" : ": " + why));
  }
  s.final = session_.workflow().final_record();
  if (s.final) {
    const int frame = s.final->reading.frame_index;
    const auto t = std::find_if(recent_truth_.rbegin(), recent_truth_.rend(),
                                [&](const auto& entry) { return entry.first == frame; });
    if (t != recent_truth_.rend()) s.final_truth = t->second;
  }
  Result<nav::ReportOutput> out = session_.finish(options_.report_dir, options_.report);
  if (!out) return out.take_error();
  s.report = out->html;
  return s;
}

}  // namespace tofnav::pipeline
