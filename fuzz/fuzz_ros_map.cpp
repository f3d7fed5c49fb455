// libFuzzer target: the ROS map_server YAML loader (the images it may name are in the scratch folder).
#include <cstdint>

#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = amrrt::fuzz::write_input(data, size, "map.yaml");
  try {
    amrrt::merge_occupied_cells(amrrt::load_ros_map(path));
  } catch (const amrrt::InputError&) {
  }
  return 0;
}
