#pragma once
// `tofnav serve` as a function, so that `tofnav demo --serve` runs exactly the same server.

#include <string>

#include "commands/navigate.hpp"

namespace tofnav::app {

struct ServeOptions {
  NavigateOptions nav;  ///< SOURCE (nav.dir), session, report, tools, model, plan, side, json
  double speed = 1.0;   ///< replay speed; 0 = every frame as fast as possible
  bool loop = false;    ///< replay forever
  std::string listen = "127.0.0.1";
  int igtl_port = 18944;  ///< 0 = a free port
  int http_port = 8080;   ///< 0 = a free port
  double duration_s = 0;  ///< stop after this long (0 = no limit)
  int wait_clients = 0;   ///< hold the source until this many OpenIGTLink clients
  double linger_s = 0;    ///< keep serving this long after the source ends
  int image_every = 3;    ///< every n-th frame's image to the browser view (0 = none)
};

/// Runs the server until the source ends, `duration_s`, SIGINT or SIGTERM; prints the ports
/// line first, then what navigate prints. Returns the exit code; throws CommandError.
int run_serve(const ServeOptions& options);

}  // namespace tofnav::app
