# eval: the experiments of `tofnav eval` (issue 25) as plans of independent jobs, a job's run
# (simulated recording -> pipeline -> the scoring of `tofnav track --report`), its result file,
# the merge into per-setting statistics, tables, plots (gnuplot) and the HTML report.
file(GLOB TOFNAV_EVAL_EXPERIMENTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/experiments/*.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/real/*.cpp")
add_library(tofnav_eval_core STATIC
  track_tally.cpp track_report.cpp experiment.cpp json_fields.cpp job_codec.cpp plan_io.cpp
  job_run.cpp navigation_job.cpp navigation_figures.cpp navigation_stats.cpp navigation_tables.cpp scene_changes.cpp distance_correction.cpp real_figures.cpp real_dataset.cpp real_tables.cpp merge.cpp tables.cpp plots.cpp report_html.cpp ${TOFNAV_EVAL_EXPERIMENTS})
target_include_directories(tofnav_eval_core PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(tofnav_eval_core
  PUBLIC tofnav::pipeline tofnav::sim tofnav::calib tofnav::pose tofnav::drf tofnav::nav_io tofnav::io tofnav::core
         nlohmann_json::nlohmann_json
  PRIVATE tofnav_flags)
# Each experiment file (and each real dataset's, real/) keeps its own `registered` flag: no unity batches for them.
set_source_files_properties(${TOFNAV_EVAL_EXPERIMENTS} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
tofnav_unity_build(tofnav_eval_core)

# Experiments register themselves from their own files (experiments/*.cpp); nothing refers to
# them by name, so the archive is linked whole or the linker would drop them.
add_library(tofnav_eval INTERFACE)
target_link_libraries(tofnav_eval INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,tofnav_eval_core>")
add_library(tofnav::eval ALIAS tofnav_eval)
