# nav: pelvic frame, cup angles, landmark digitisation, hip centre, workflow (pure maths and
# logic, no I/O) ...
tofnav_add_module(nav
  SOURCES cup_angles.cpp pelvic_frame.cpp landmark_checks.cpp pivot.cpp
          still_capture.cpp hip_centre.cpp navigator.cpp registration.cpp workflow.cpp
          atlas_landmarks.cpp
  DEPS tofnav::geometry tofnav::core Eigen3::Eigen)

# nav_io: the edge of nav -- session journal (SQLite), sessions, plan import, export, report.
tofnav_add_module(nav_io
  SOURCES journal.cpp journal_codec.cpp session.cpp plan_io.cpp session_export.cpp report.cpp
          run_process.cpp gnuplot.cpp journal_check.cpp
  DEPS tofnav::nav
  PRIVATE_DEPS SQLite::SQLite3 nlohmann_json::nlohmann_json)
