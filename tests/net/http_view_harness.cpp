// A scripted session for the browser view, until `tofnav serve` drives the real one: starts an
// HttpServer on a free 127.0.0.1 port, prints its URL as the first stdout line and, once
// --wait-streams event streams are open, plays at --rate states per second:
//   current 120 frames  angles that change (RI 36..44, RA 12..18), images with the overlay
//   stale    60 frames  the last angles, impactor unverified
//   lost     30 frames  no angles, impactor lost
//   current  30 frames  found again
// then stops publishing (a source that blocks: the page's own watchdog must turn it stale, then
// lost). --loop plays it again after 2 s, for looking at the page by hand. Exits at the end of
// stdin (the test's pipe closing) or on SIGTERM.
//   http_view_harness [--wait-streams N] [--rate HZ] [--loop] [--port P]

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "net/http_server.hpp"

namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
constexpr int kWidth = 640, kHeight = 576;

struct Options {
  int wait_streams = 0;
  double rate_hz = 30;
  bool loop = false;
  int port = 0;
};

struct Reading {
  double ri_deg = 0, ra_deg = 0;
};

double unix_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(system_clock::now().time_since_epoch()).count();
}

/// The six angles from RI and RA through the cup axis (Murray 1993, as DESIGN.md).
json angles(Reading r) {
  const double ri = r.ri_deg * kPi / 180, ra = r.ra_deg * kPi / 180;
  const double a_a = std::sin(ra), lat = std::cos(ra) * std::sin(ri);
  const double minus_s = std::cos(ra) * std::cos(ri);
  const double deg = 180 / kPi;
  return {{"radiographic_inclination_deg", r.ri_deg},
          {"radiographic_anteversion_deg", r.ra_deg},
          {"operative_inclination_deg", std::asin(lat) * deg},
          {"operative_anteversion_deg", std::atan2(a_a, minus_s) * deg},
          {"anatomical_inclination_deg", std::acos(minus_s) * deg},
          {"anatomical_anteversion_deg", std::atan2(a_a, lat) * deg}};
}

/// The impactor's outline (shaft and cup) for a frame, in image pixels.
std::vector<std::pair<double, double>> impactor_outline(int frame) {
  const double swing = 0.15 * std::sin(frame * 0.08);
  const double cx = 250 + 30 * std::sin(frame * 0.05), cy = 330;
  const double dx = std::cos(-0.75 + swing), dy = std::sin(-0.75 + swing);
  std::vector<std::pair<double, double>> points;
  const double length = 230, half = 9, cup = 46;
  points.push_back({cx - dy * half, cy + dx * half});
  points.push_back({cx - dy * half - dx * length, cy + dx * half - dy * length});
  points.push_back({cx + dy * half - dx * length, cy - dx * half - dy * length});
  points.push_back({cx + dy * half, cy - dx * half});
  const double ux = cx + dx * cup * 0.8, uy = cy + dy * cup * 0.8;
  const double start = std::atan2(dy, dx);
  for (int k = 0; k <= 16; ++k) {  // the cup's rim, a half circle facing away from the shaft
    const double a = start - kPi / 2 + kPi * k / 16.0;
    points.push_back({ux + cup * std::cos(a), uy + cup * std::sin(a)});
  }
  return points;
}

const std::vector<std::pair<double, double>> kMarkers = {
    {470, 380}, {522, 362}, {503, 433}, {452, 450}};

/// A depth-like grey image: a floor gradient (computed once), the DRF markers and the impactor.
std::vector<std::uint8_t> grey_image(int frame, bool impactor_visible) {
  static const std::vector<std::uint8_t> background = [] {
    std::vector<std::uint8_t> grey(kWidth * kHeight);
    for (int v = 0; v < kHeight; ++v) {
      for (int u = 0; u < kWidth; ++u) {
        double value = 40 + 60.0 * v / kHeight + 10 * std::sin(u * 0.02 + v * 0.01);
        for (auto [mu, mv] : kMarkers) {
          if ((u - mu) * (u - mu) + (v - mv) * (v - mv) < 36) value = 255;
        }
        grey[v * kWidth + u] = static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
      }
    }
    return grey;
  }();
  std::vector<std::uint8_t> grey = background;
  if (!impactor_visible) return grey;
  const auto outline = impactor_outline(frame);
  const auto [x0, y0] = outline.front();  // the shaft's start
  const auto [x1, y1] = outline[1];       // its far end
  const auto [cx, cy] = outline[4 + 8];   // the middle of the cup's rim
  auto near_segment = [](double u, double v, double ax, double ay, double bx, double by) {
    const double t = std::clamp(((u - ax) * (bx - ax) + (v - ay) * (by - ay)) /
                                    ((bx - ax) * (bx - ax) + (by - ay) * (by - ay)),
                                0.0, 1.0);
    return std::hypot(u - ax - t * (bx - ax), v - ay - t * (by - ay));
  };
  const double ux = (outline[4].first + outline[20].first) / 2;
  const double uy = (outline[4].second + outline[20].second) / 2;
  const double cup = std::hypot(cx - ux, cy - uy);
  for (int v = 0; v < kHeight; ++v) {
    for (int u = 0; u < kWidth; ++u) {
      const double shaft = near_segment(u, v, x0, y0, x1, y1);
      const double rim = std::hypot(u - ux, v - uy);
      double value = 0;
      if (shaft < 9) value = 150 - 4 * shaft;
      if (rim < cup) value = std::max(value, 200.0 - 60.0 * rim / cup);
      if (value > 0) grey[v * kWidth + u] = static_cast<std::uint8_t>(value);
    }
  }
  return grey;
}

json frame_state(int index, const std::string& validity, const Reading* reading,
                 const std::string& reason) {
  const bool lost = validity == "lost";
  json overlay = {{"width", kWidth}, {"height", kHeight}, {"image_index", index}};
  overlay["impactor"] = json::array();
  if (!lost) {
    for (auto [u, v] : impactor_outline(index)) overlay["impactor"].push_back({u, v});
  }
  overlay["markers"] = json::array();
  for (auto [u, v] : kMarkers) overlay["markers"].push_back({u, v});
  json s = {
      {"index", index},
      {"t_ms", index * 1000.0 / 30},
      {"capture_unix_ms", unix_ms()},
      {"phase", "navigation"},
      {"next_step",
       lost ? "bring the impactor into view" : "bring the impactor to the planned orientation"},
      {"reference_status", "tracking"},
      {"impactor_status", lost                  ? "lost"
                          : validity == "stale" ? "unverified"
                                                : "tracking"},
      {"impactor_confirmed", true},
      {"tools", {{"pelvic-drf", "tracking"}, {"pointer", "lost"}}},
      {"validity", validity},
      {"reason", reason},
      {"target", {{"radiographic_inclination_deg", 40}, {"radiographic_anteversion_deg", 15}}},
      {"stats",
       {{"fps", 30.0},
        {"latency_ms", {{"p50", 4.1}, {"p99", 9.0}}},
        {"frames_processed", index + 1},
        {"frames_dropped", 0}}},
      {"overlay", overlay},
      {"source", "running"}};
  if (reading) {
    s["angles"] = angles(*reading);
    s["in_safe_zone"] =
        std::abs(reading->ri_deg - 40) <= 10 && std::abs(reading->ra_deg - 15) <= 10;
  }
  return s;
}

struct Phase {
  const char* validity;
  int frames;
};
// Long enough for a screenshot in each of the first two (1.5 s each on a loaded 2-core machine).
constexpr Phase kScript[] = {{"current", 120}, {"stale", 60}, {"lost", 30}, {"current", 30}};

/// One pass of the script; frames are numbered on from `first`. Returns the next frame number.
int play(tofnav::net::HttpServer& server, const Options& options, int first,
         const std::atomic<bool>& quit) {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / options.rate_hz));
  auto next = std::chrono::steady_clock::now();
  Reading last;
  int index = first;
  for (const Phase& phase : kScript) {
    const std::string validity = phase.validity;
    for (int k = 0; k < phase.frames && !quit; ++k, ++index) {
      if (validity == "current") {
        last = {40 + 4 * std::sin(index * 0.21), 15 + 3 * std::cos(index * 0.13)};
      }
      const std::string reason =
          validity == "lost"    ? "impactor not found"
          : validity == "stale" ? "impactor not verified for " + std::to_string(k + 1) + " frames"
                                : "";
      server.publish_image(index, kWidth, kHeight, grey_image(index, validity != "lost"));
      server.publish_state(
          frame_state(index, validity, validity == "lost" ? nullptr : &last, reason));
      next += period;
      std::this_thread::sleep_until(next);
    }
  }
  return index;
}

bool parse(int argc, char** argv, Options& options) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--loop") {
      options.loop = true;
    } else if (arg == "--wait-streams" && has_value) {
      options.wait_streams = std::stoi(argv[++i]);
    } else if (arg == "--rate" && has_value) {
      options.rate_hz = std::stod(argv[++i]);
    } else if (arg == "--port" && has_value) {
      options.port = std::stoi(argv[++i]);
    } else {
      std::cerr << "usage: http_view_harness [--wait-streams N] [--rate HZ] [--loop] [--port P]\n";
      return false;
    }
  }
  return options.rate_hz > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!parse(argc, argv, options)) return 2;
  tofnav::net::HttpServerOptions http;
  http.port = options.port;
  auto server = tofnav::net::HttpServer::start(http);
  if (!server) {
    std::cerr << server.error() << "\n";
    return 1;
  }
  std::cout << (*server)->url() << std::endl;
  std::atomic<bool> quit{false};
  std::thread script([&] {
    auto& s = **server;
    s.publish_state({{"index", 0},
                     {"t_ms", 0.0},
                     {"capture_unix_ms", unix_ms()},
                     {"phase", "tool check"},
                     {"next_step", "show the impactor to the camera"},
                     {"validity", "none"},
                     {"reference_status", "lost"},
                     {"impactor_status", "lost"},
                     {"source", "running"}});
    while (!quit && s.event_streams() < options.wait_streams) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    int index = 1;
    do {
      index = play(s, options, index, quit);
      for (int i = 0; i < 200 && options.loop && !quit; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    } while (options.loop && !quit);
  });
  for (std::string line; std::getline(std::cin, line);) {
  }
  quit = true;
  script.join();
  return 0;
}
