tofnav_add_module(core DEPS Eigen3::Eigen nlohmann_json::nlohmann_json)
