#pragma once
// Shared by the fuzz targets: a scratch folder holding the fixtures that fuzzed files refer to,
// and a way to hand libFuzzer's bytes to a loader that reads a file.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace amrrt::fuzz {

/// A per-process folder with copies of tests/data's images (a fuzzed ROS map YAML names them).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path d = fs::temp_directory_path() / ("amrrt_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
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
