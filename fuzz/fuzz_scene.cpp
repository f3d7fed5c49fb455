// libFuzzer target: the scene parser (YAML text -> validated Scene; map files resolve in tests/data).
// Only InputError may leave it.
#include <cstdint>
#include <string>

#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    amrrt::parse_scene(text, "fuzz.yaml", AMRRT_TEST_DATA_DIR);
  } catch (const amrrt::InputError&) {
  }
  return 0;
}
