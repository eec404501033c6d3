# The one JSON field reader every parser uses (src/core/json_fields), against hostile input;
# the streaming error statistics (src/core/stats) against summarize().
tofnav_add_test(core_tests SOURCES json_fields_test.cpp stats_test.cpp DEPS tofnav::core tofnav_rapidcheck)
