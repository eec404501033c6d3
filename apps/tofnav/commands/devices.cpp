// tofnav devices: the depth cameras connected now that tofnav can open (OpenNI2 devices), with
// the source URI to give track / navigate / serve / calibrate. None connected is no error.
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "command.hpp"
#include "sensor/openni2_source.hpp"

namespace tofnav::app::devices_command {
namespace {

int run() {
  auto devices = sensor::list_openni2_devices();
  if (!devices) throw CommandError{devices.error()};
  if (devices->empty()) {
    std::printf("no OpenNI2 devices connected\n");
    return 0;
  }
  for (const auto& d : *devices) {
    std::printf("%s%s  %s %s (USB %04x:%04x)\n", sensor::kOpenNi2Scheme, d.uri.c_str(),
                d.vendor.c_str(), d.name.c_str(), static_cast<unsigned>(d.usb_vendor_id),
                static_cast<unsigned>(d.usb_product_id));
  }
  return 0;
}

const bool registered =
    register_command({"devices", "List the connected depth cameras (OpenNI2) and their source URIs",
                      95, [](CLI::App&) { return [] { return run(); }; }});

}  // namespace
}  // namespace tofnav::app::devices_command
