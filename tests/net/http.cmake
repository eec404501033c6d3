# The browser view's HTTP server: C++ tests, the scripted harness and the headless-Chromium test.
if(TARGET tofnav_net)
  tofnav_add_test(net_http_tests
    SOURCES http_server_test.cpp
    DEPS tofnav::net PNG::PNG nlohmann_json::nlohmann_json
    TIMEOUT 120)

  # Serves a scripted session (tests/browser/view_test.mjs drives a page against it).
  add_executable(http_view_harness http_view_harness.cpp)
  target_link_libraries(http_view_harness PRIVATE tofnav::net nlohmann_json::nlohmann_json
                                                  tofnav_flags)

  # The browser test: node + playwright-core (tests/browser, installed by scripts/bootstrap) and
  # Debian's chromium. It exits 77 (skipped, with the reason) when either is missing.
  find_program(TOFNAV_NODE node)
  set(_tofnav_browser_dir "${PROJECT_SOURCE_DIR}/tests/browser")
  if(TOFNAV_NODE)
    add_test(NAME net.browser_view
             COMMAND "${TOFNAV_NODE}" "${_tofnav_browser_dir}/view_test.mjs"
                     --artefacts "${CMAKE_CURRENT_BINARY_DIR}/browser"
                     -- $<TARGET_FILE:http_view_harness> --wait-streams 2)
  else()
    add_test(NAME net.browser_view
             COMMAND sh -c "echo 'net.browser_view skipped: node not found (run scripts/bootstrap)'; exit 77")
  endif()
  set_tests_properties(net.browser_view PROPERTIES LABELS browser TIMEOUT 60
                                                   SKIP_RETURN_CODE 77)
endif()
