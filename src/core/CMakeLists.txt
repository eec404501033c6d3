tofnav_add_module(core SOURCES json_fields.cpp stats.cpp DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
