// `--params` JSON (tracker, drf_anchor and background fields); a file it takes prints and
// parses back.
#include <cstdlib>

#include "fuzz_util.hpp"
#include "pipeline/params_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto p = tofnav::pipeline::parse_pipeline_params(tofnav::fuzz::text(data, size), "fuzz");
  if (p && !tofnav::pipeline::parse_pipeline_params(tofnav::pipeline::pipeline_params_json(*p),
                                                    "printed"))
    std::abort();  // what was taken prints as a file that is taken again
  return 0;
}
