// Surgical plan JSON, and the registration made from it.
#include "fuzz_util.hpp"
#include "nav/plan_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto plan = tofnav::nav::parse_plan(std::string(tofnav::fuzz::text(data, size)), "fuzz");
  if (plan)
    (void)tofnav::nav::plan_registration(*plan, plan->side.value_or(tofnav::nav::HipSide::right));
  return 0;
}
