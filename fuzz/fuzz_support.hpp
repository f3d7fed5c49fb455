#pragma once
// Shared by the fuzz targets: a scratch folder holding the fixtures that fuzzed files refer to,
// and a way to hand libFuzzer's bytes to a loader that reads a file.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "scratch_dir.hpp"

namespace amrrt::fuzz {

/// A per-process folder with copies of tests/data's images (a fuzzed ROS map YAML names them).
/// Removed when the fuzzer exits normally (test::scratch_dir).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path& dir = []() -> const std::filesystem::path& {
    namespace fs = std::filesystem;
    const fs::path& d = test::scratch_dir("amrrt_fuzz");
    for (const char* image : {"map_p5.pgm", "map_p2.pgm", "map_grey8.png"})
      fs::copy_file(fs::path(AMRRT_TEST_DATA_DIR) / image, d / image, fs::copy_options::overwrite_existing);
    return d;
  }();
  return dir;
}

/// Writes the input to `name` inside scratch_dir() and returns its path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const char* name) {
  const std::string path = (scratch_dir() / name).string();
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace amrrt::fuzz
