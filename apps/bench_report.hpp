#pragma once
/// @file
/// amrrt_bench's reports from a sweep's runs: the markdown of Table 1 (fixed iteration count)
/// and of the anytime comparison, and one OMPL benchmark log per scene and mode (the format
/// ompl::tools::Benchmark writes and ompl_benchmark_statistics reads). Cells are median
/// [first quartile, third quartile] over the seeds.
///
/// Units: metres and seconds.

#include <filesystem>
#include <string>
#include <vector>

#include "bench_runner.hpp"
#include "bench_support.hpp"

namespace amrrt::apps {

/// Where and when the runs were measured (for the reports' headers).
struct Machine {
  std::string date;      ///< UTC, "YYYY-MM-DD HH:MM:SS UTC"
  std::string hostname;  ///< empty when unknown
  std::string cpu;       ///< /proc/cpuinfo's first model name; empty when unknown
  unsigned cores = 0;    ///< std::thread::hardware_concurrency()
};

/// The machine now.
Machine machine_info();

/// What the reports state about how the sweep was run.
struct ReportSettings {
  std::string command;           ///< the command line, shell-quoted
  unsigned jobs = 1;             ///< child processes at a time
  std::string out_dir;           ///< the OMPL logs go to out_dir/ompl/
  double run_timeout_s = 600.0;  ///< the time limit the logs state for iteration-limited runs
};

/// `value` with `decimals` decimals, "–" when it is not finite.
std::string fixed(double value, int decimals);

/// "XmYYs", or "XhYYm" from an hour on (seconds rounded).
std::string format_duration(double seconds);

/// One line on a finished run for the progress output (scene, planner, seed, length or
/// status, nodes, times).
std::string progress_line(const RunResult& r);

/// Writes `text` to `file`. @throws std::runtime_error when the file cannot be written.
void write_text(const std::filesystem::path& file, const std::string& text);

/// The markdown report: a header (machine, OMPL version, command, run counts; wall_s of the
/// sweep, or 0 for runs merged from CSV files), Table 1 of the iteration-limited runs, the
/// anytime table of the time-budget runs (each when there are such runs), then `fig2_note`.
/// Scenes and planners appear in the order of `scenes` and planner_names().
std::string report_markdown(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes,
                            const ReportSettings& settings, const Machine& machine, double wall_s,
                            const std::string& fig2_note);

/// Writes settings.out_dir/ompl/SCENE-MODE.log for each scene and mode (iteration limit or
/// time budget) that has runs; total_time_s is the sweep's wall time as the logs state it.
/// @returns the files written. @throws std::runtime_error when a log cannot be written.
std::vector<std::filesystem::path> write_ompl_logs(const std::vector<RunResult>& results,
                                                   const std::vector<SceneEntry>& scenes,
                                                   const ReportSettings& settings, double total_time_s,
                                                   const Machine& machine);

}  // namespace amrrt::apps
