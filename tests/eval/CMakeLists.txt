# eval: plans, the job codec, the merge and its hostile inputs, a job's simulated source (fast);
# the whole command against `tofnav track --report` and through GNU parallel (the binary, slow).
tofnav_add_test(eval_tests
  SOURCES plan_test.cpp merge_test.cpp job_test.cpp track_tally_test.cpp navigation_test.cpp
  DEPS tofnav::eval)
tofnav_add_test(eval_command_tests
  SOURCES eval_command_test.cpp
  DEPS nlohmann_json::nlohmann_json
  LABELS slow TIMEOUT 600)
target_compile_definitions(eval_command_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
add_dependencies(eval_command_tests tofnav)
# The `real` experiment on the shared real data (a few seconds) and its hostile inputs.
tofnav_add_test(eval_real_tests
  SOURCES real_test.cpp real_readers_test.cpp
  DEPS tofnav::eval)
