// libFuzzer target: the Moving AI loaders. The same bytes are read as a .map and as a .scen file.
#include <cstdint>

#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = amrrt::fuzz::write_input(data, size, "fuzz.map");
  try {
    amrrt::merge_occupied_cells(amrrt::load_movingai_map(path, 0.5, {1.0, -2.0}));
  } catch (const amrrt::InputError&) {
  }
  try {
    amrrt::load_movingai_scenarios(path);
  } catch (const amrrt::InputError&) {
  }
  return 0;
}
