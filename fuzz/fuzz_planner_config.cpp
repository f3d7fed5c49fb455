// libFuzzer target: the scene file's planner: and vehicle: blocks (MotionPlannerConfig).
#include <cstdint>
#include <string>

#include "amrrt/pipeline/motion_planner.hpp"
#include "amrrt/scene/input_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    amrrt::parse_motion_planner_config(text, "fuzz.yaml").validate();
  } catch (const amrrt::InputError&) {
  }
  return 0;
}
