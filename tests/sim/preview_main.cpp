// sim_preview SCENE [FRAME...] [--preset P] [--out DIR]: writes 8-bit previews (depth in
// false colour, amplitude, colour, mask, and in white the pixels that adaptive supersampling
// sampled n x n) of simulated frames for a person to look at.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/simulator.hpp"

using namespace tofnav;

int main(int argc, char** argv) {
  sim::SceneRequest req;
  std::string out = "/tmp/sim-preview";
  std::vector<int> frames;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--preset" && i + 1 < argc) {
      req.preset = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--distance" && i + 1 < argc) {
      req.distance_mm = std::atof(argv[++i]);
    } else if (i == 1) {
      req.scene = a;
    } else {
      frames.push_back(std::atoi(a.c_str()));
    }
  }
  if (frames.empty()) frames = {0};
  req.frames = 1 + *std::max_element(frames.begin(), frames.end());
  auto scene = sim::build_scene(req);
  if (!scene) {
    std::fprintf(stderr, "%s\n", scene.error().c_str());
    return 1;
  }
  sim::Renderer r(*scene, *sim::preset(req.preset), sim::render_options(req));
  std::system(("mkdir -p " + out).c_str());
  for (int f : frames) {
    const sim::RenderedFrame rf = r.render(f);
    const auto& d = rf.tof.depth_mm;
    cv::Mat depth(d.height, d.width, CV_8UC1), amp(d.height, d.width, CV_8UC1),
        mask(d.height, d.width, CV_8UC3), samples(d.height, d.width, CV_8UC1);
    float lo = 1e9, hi = 0;
    for (float z : d.pixels) {
      if (std::isfinite(z)) lo = std::min(lo, z), hi = std::max(hi, z);
    }
    for (int y = 0; y < d.height; ++y) {
      for (int x = 0; x < d.width; ++x) {
        const float z = d(x, y);
        depth.at<std::uint8_t>(y, x) =
            std::isfinite(z)
                ? static_cast<std::uint8_t>(1 + 254 * (z - lo) / std::max(hi - lo, 1.f))
                : 0;
        amp.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(
            std::min(255.0, 255.0 * std::log1p(rf.tof.amplitude(x, y)) / std::log1p(65535.0)));
        samples.at<std::uint8_t>(y, x) = rf.tof.samples(x, y) > 1 ? 255 : 0;
        const int m = rf.tof.mask(x, y);
        mask.at<cv::Vec3b>(y, x) =
            m ? cv::Vec3b((m * 67) % 256, (m * 151) % 256, (m * 29 + 90) % 256)
              : cv::Vec3b(0, 0, 0);
      }
    }
    cv::Mat colored;
    cv::applyColorMap(depth, colored, cv::COLORMAP_TURBO);
    colored.setTo(cv::Scalar(0, 0, 0), depth == 0);
    const std::string base = out + "/" + req.scene + "_" + req.preset + "_" + std::to_string(f);
    cv::imwrite(base + "_depth.png", colored);
    cv::imwrite(base + "_amplitude.png", amp);
    cv::imwrite(base + "_mask.png", mask);
    cv::imwrite(base + "_supersampled.png", samples);
    if (!rf.color.empty()) {
      cv::Mat c(rf.color.height, rf.color.width, CV_8UC3);
      for (int y = 0; y < c.rows; ++y) {
        for (int x = 0; x < c.cols; ++x) {
          const Rgb8 p = rf.color(x, y);
          c.at<cv::Vec3b>(y, x) = cv::Vec3b(p.b, p.g, p.r);
        }
      }
      cv::imwrite(base + "_color.png", c);
    }
    std::printf("%s: depth %.0f..%.0f mm, phase '%s'\n", base.c_str(), lo, hi, rf.phase.c_str());
    for (const auto& [name, t] : rf.truth.objects) {
      const Eigen::Vector3d p = t.to_camera.translation();
      std::printf("  %-10s at (%7.1f %7.1f %7.1f) visible %.3f\n", name.c_str(), p.x(), p.y(),
                  p.z(), t.visible_fraction);
    }
  }
  return 0;
}
