#pragma once
// The deterministic session the journal writer helper runs and the kill test checks.

#include <cmath>

#include "nav/nav_fixtures.hpp"
#include "nav/registration.hpp"
#include "nav/session.hpp"

namespace tofnav::nav::writer {

inline SessionSetup setup() {
  SessionSetup s;
  s.navigation.side = HipSide::right;
  // The cup sweeps on every frame (below): the final record is the last reading itself, which
  // the tests check exactly (the fit over a held cup: Workflow.FinalRecordIs...).
  s.navigation.final_window_ms = 0;
  return s;
}

inline ToolCheck tools() {
  ToolCheck t;
  t.reference = TrackStatus::tracking;
  t.impactor = TrackStatus::tracking;
  t.pointer = TrackStatus::tracking;
  PivotCalibration p;
  p.ok = true;
  p.rms = 0.31;
  p.max_residual = 0.8;
  p.samples = 120;
  p.rotation_range = radians(35);
  p.tip_in_marker = {0, -180, 0};
  t.pivot = p;
  return t;
}

inline Registration registration() {
  return *make_registration(LandmarkSource::plan, fixtures::typical_landmarks(), {}, {},
                            HipSide::right);
}

/// Radiographic angles of frame f (radians).
inline double inclination(int f) {
  return radians(40.0 + 6.0 * std::sin(f / 45.0));
}
inline double anteversion(int f) {
  return radians(15.0 + 5.0 * std::cos(f / 60.0));
}
/// Every 37th frame the impactor is lost (never the last one).
inline bool lost(int f, int frames) {
  return f % 37 == 36 && f != frames - 1;
}

inline NavigationFrame frame(int f, int frames) {
  NavigationFrame n = fixtures::tracked_frame(
      f, 1000.0 + 33.0 * f,
      fixtures::impactor_pose(inclination(f), anteversion(f), HipSide::right));
  if (lost(f, frames)) n.impactor_status = TrackStatus::lost;
  return n;
}

inline MeasurementExtras extras(int f) {
  MeasurementExtras e;
  e.truth_inclination = inclination(f);
  e.truth_anteversion = anteversion(f);
  return e;
}

}  // namespace tofnav::nav::writer
