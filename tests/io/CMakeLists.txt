tofnav_add_test(io_tests
  SOURCES ply_test.cpp pcd_test.cpp lzf_test.cpp vtk_test.cpp stl_test.cpp fuzz_test.cpp
          summary_test.cpp data_tree_test.cpp allocation_test.cpp
  DEPS tofnav::io nanoflann::nanoflann)

# `tofnav inspect` end to end (runs the built binary).
tofnav_add_test(io_inspect_tests SOURCES inspect_test.cpp DEPS nlohmann_json::nlohmann_json)
add_dependencies(io_inspect_tests tofnav)
target_compile_definitions(io_inspect_tests PRIVATE TOFNAV_EXE="$<TARGET_FILE:tofnav>")
