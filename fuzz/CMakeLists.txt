# libFuzzer harnesses, one per parser (issue 21). Built only with -DTOFNAV_FUZZ=ON by clang
# (`make fuzz`: build-fuzz, CC=clang-14 CXX=clang++-14); scripts/fuzz runs them.
set(TOFNAV_FUZZ_TARGETS
    ply:io stl:io vtk:io pcd:io plus_mha:io
    recording_json:sensor groundtruth:sensor png:sensor azure_calibration:sensor mkv:sensor oni:sensor
    marker_geometry:drf plan:nav_io calibration:calib scenario:sim igtl_input:net
    igtl_image:net http:net instrument_model:model model_cache:pose eval_job_result:eval
    plus_config:eval params:pipeline)
foreach(entry IN LISTS TOFNAV_FUZZ_TARGETS)
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 module)
  if(NOT TARGET tofnav_${module})
    continue()
  endif()
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE tofnav::${module} tofnav_flags)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND built fuzz_${name})
endforeach()
# The instrument model's harness parses its input as a mesh first.
if(TARGET fuzz_instrument_model)
  target_link_libraries(fuzz_instrument_model PRIVATE tofnav::io)
endif()
add_custom_target(fuzz_targets DEPENDS ${built})
