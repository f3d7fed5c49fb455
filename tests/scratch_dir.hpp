#pragma once
// A test process's own folder under the system's temporary directory, removed with its contents
// when the process exits: ctest runs every test in a process of its own, so a folder per pid kept
// after the run piles up (thousands after a few runs). Also used by the fuzz targets.

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

namespace amrrt::test {

/// TMPDIR/PREFIX_PID, created on first use; removed at exit by the process that created it (a
/// forked child that exits normally leaves it to its parent). @pre one prefix per process: later
/// calls return the first call's folder.
inline const std::filesystem::path& scratch_dir(const std::string& prefix) {
  struct Folder {
    std::filesystem::path path;
    pid_t owner = getpid();
    explicit Folder(std::filesystem::path p) : path(std::move(p)) {
      std::filesystem::create_directories(path);
    }
    Folder(const Folder&) = delete;
    Folder& operator=(const Folder&) = delete;
    ~Folder() {
      std::error_code ignored;  // nothing to report from a destructor at exit
      if (getpid() == owner) std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder(std::filesystem::temp_directory_path() /
                             (prefix + "_" + std::to_string(getpid())));
  return folder.path;
}

}  // namespace amrrt::test
