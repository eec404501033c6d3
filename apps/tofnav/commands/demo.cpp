// tofnav demo [--out DIR] [--preset P] [--seed S]
// The main job on its built-in default: simulate the `thr` scene (pointer pivot and landmark
// digitisation, then the impactor brought to the planned cup orientation) into a recording and
// run the whole navigation workflow on it exactly as `tofnav navigate` does, frame by frame as
// it is rendered, and print the final cup angles against the simulator's truth and where the
// recording, session and report were written.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "commands/navigate.hpp"
#include "commands/serve.hpp"
#include "sim/record.hpp"
#include "sim/simulator.hpp"

namespace tofnav::app::demo_command {
namespace {

namespace fs = std::filesystem;

struct Options {
  std::string out = "out/demo";
  std::string preset = "azure-nfov";
  std::uint64_t seed = 1;
  int frames = 560;
  bool color = false;
  int supersampling = 3;
  JsonOutput json;
  bool serve = false;
  int http_port = 8080, igtl_port = 18944;
};

/// The demo's scene: thr, as the options say.
sim::SceneRequest scene_request(const Options& o) {
  sim::SceneRequest req;
  req.scene = "thr";
  req.preset = o.preset;
  req.frames = o.frames;
  req.seed = o.seed;
  req.color = o.color;
  req.supersampling = o.supersampling;
  return req;
}

/// --serve: the demo's recording (simulated first when absent) served live, in a loop.
int serve_demo(const Options& o, const fs::path& recording) {
  if (!fs::exists(recording / "recording.json")) {
    const sim::SceneRequest req = scene_request(o);
    auto source = sim::make_simulated_source(req);
    if (!source) throw CommandError{source.error()};
    sim::RecordOptions ro;
    ro.overwrite = true;
    ro.generator = "tofnav demo";
    auto recorded = sim::make_recording_source(std::move(*source), recording, ro);
    if (!recorded) throw CommandError{recorded.error()};
    spdlog::info("demo: simulating {} into {} first", req.scene, recording.string());
    while (auto frame = (*recorded)->next()) {
      if (!*frame) throw CommandError{frame->error()};
    }
  }
  ServeOptions so;
  so.nav.dir = recording.string();
  const fs::path out = o.out;
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm"})
    fs::remove((out / "serve-session.db").string() + suffix, ec);
  so.nav.session = (out / "serve-session.db").string();
  so.nav.report = (out / "serve-report").string();
  so.nav.quiet = true;
  so.loop = true;
  so.http_port = o.http_port;
  so.igtl_port = o.igtl_port;
  spdlog::info(
      "demo: serving {} in a loop; open the browser view at the URL below, connect 3D "
      "Slicer's OpenIGTLinkIF to the OpenIGTLink port; Ctrl-C to stop",
      recording.string());
  return run_serve(so);
}

int run(const Options& o) {
  const auto start = std::chrono::steady_clock::now();
  const fs::path out = o.out;
  const fs::path recording = out / ("thr-" + o.preset);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw CommandError{out.string() + ": cannot create: " + ec.message()};
  if (o.serve) return serve_demo(o, recording);

  const sim::SceneRequest req = scene_request(o);
  auto source = sim::make_simulated_source(req);
  if (!source) throw CommandError{source.error()};
  // The frames are recorded as they are rendered and navigated as they come (the pipeline's
  // acquisition thread renders while its processing thread tracks): one pass, both cores.
  const std::string& text = (*source)->metadata_json();
  const nlohmann::json metadata =
      text.empty() ? nlohmann::json::object() : nlohmann::json::parse(text);
  spdlog::info(
      "demo: simulating {} ({} frames, {}, {}x{} supersampling{}) into {} and navigating it "
      "(tool check, pivot, landmarks, cup)",
      req.scene, req.frames, req.preset, req.supersampling, req.supersampling,
      req.color ? ", colour" : "", recording.string());
  sim::RecordOptions ro;
  ro.overwrite = true;
  ro.generator = "tofnav demo";
  auto recorded = sim::make_recording_source(std::move(*source), recording, ro);
  if (!recorded) throw CommandError{recorded.error()};
  // A fresh session each time: the demo owns its output folder.
  const fs::path session = out / "session.db";
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(session.string() + suffix, ec);
  NavigateOptions nav;
  nav.dir = recording.string();
  nav.session = session.string();
  nav.report = (out / "report").string();
  nav.json = o.json;
  nav.json_writer = std::make_shared<JsonWriter>(nav.json);
  nav.quiet = true;
  const int rc = run_navigate(nav, **recorded, metadata);
  spdlog::info("demo: done in {:.0f} s",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return rc;
}

const bool registered = register_command(
    {"demo", "Simulate the THR scene and navigate it end to end (what `make demo` runs)", 5,
     [](CLI::App& cmd) {
       auto o = std::make_shared<Options>();
       cmd.add_option("--out", o->out, "Output folder (recording, session, report)")
           ->capture_default_str();
       cmd.add_option("--preset", o->preset, "Sensor preset: azure-nfov, kinect-v2, pmd-224")
           ->capture_default_str();
       cmd.add_option("--seed", o->seed, "Simulator seed")->capture_default_str();
       cmd.add_option("--frames", o->frames, "Frames of the thr scene (560 = all of it)")
           ->capture_default_str();
       cmd.add_option("--supersampling", o->supersampling,
                      "n x n sub-samples per ToF pixel (mixed pixels at edges)")
           ->capture_default_str()
           ->check(CLI::Range(1, 8));
       cmd.add_flag("--color", o->color,
                    "Also render the colour camera (the DRF's second cue; +40 % simulation time)");
       add_json_options(cmd, o->json, "the final summary as one object");
       cmd.add_flag("--serve", o->serve,
                    "Serve the demo's recording live in a loop (tofnav serve): browser view and "
                    "OpenIGTLink; simulated first if absent");
       cmd.add_option("--http-port", o->http_port, "With --serve: browser view port")
           ->capture_default_str();
       cmd.add_option("--igtl-port", o->igtl_port, "With --serve: OpenIGTLink port")
           ->capture_default_str();
       return [o] { return run(*o); };
     }});

}  // namespace
}  // namespace tofnav::app::demo_command
