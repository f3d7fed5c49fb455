// libFuzzer target: CollisionWorld built from every scene the parser accepts, and a few queries on it.
// A scene the loader accepts must build; only the loader's InputError may leave.
#include <cstdint>
#include <string>

#include "amrrt/scene/collision_world.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  amrrt::Scene scene;
  try {
    scene = amrrt::parse_scene(text, "fuzz.yaml", AMRRT_TEST_DATA_DIR);  // maps resolve there
  } catch (const amrrt::InputError&) {
    return 0;
  }
  const amrrt::CollisionWorld world(scene);
  // The loader proved the start and goal footprints clear of every obstacle.
  if (!world.is_valid(scene.start) || !world.is_valid(scene.goal)) __builtin_trap();
  world.is_motion_valid(scene.start, scene.goal);
  world.clearance(scene.start);
  return 0;
}
