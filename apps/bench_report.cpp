#include "bench_report.hpp"

#include <ompl/config.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "amrrt/scene/scene_io.hpp"
#include "planner_registry.hpp"
#include "support/checked_int.hpp"

namespace amrrt::apps {

namespace fs = std::filesystem;

std::string format_duration(double seconds) {
  char buffer[32];
  const int s = detail::clamped_int(std::round(seconds), 0, 999999999);  // an ETA: no error for a wild one
  if (s >= 3600)
    std::snprintf(buffer, sizeof buffer, "%dh%02dm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%dm%02ds", s / 60, s % 60);
  return buffer;
}

std::string progress_line(const RunResult& r) {
  char line[256];
  if (r.exact)
    std::snprintf(line, sizeof line,
                  "%-9s %-15s seed %3u %s: %.3f m (x%.4f), %zu nodes, %llu it, %.3f s (CPU %.3f s)",
                  r.scene.c_str(), r.planner.c_str(), r.seed, r.time_limit_s > 0 ? "budget" : "iters ",
                  r.path_length, r.path_length / r.reference_length, r.nodes,
                  static_cast<unsigned long long>(r.iterations), r.time_s, r.cpu_time_s);
  else
    std::snprintf(line, sizeof line, "%-9s %-15s seed %3u %s: unsolved (%s%s%s), %zu nodes, %.3f s",
                  r.scene.c_str(), r.planner.c_str(), r.seed, r.time_limit_s > 0 ? "budget" : "iters ",
                  r.status.c_str(), r.error.empty() ? "" : ": ", r.error.c_str(), r.nodes, r.time_s);
  return line;
}

Machine machine_info() {
  Machine m;
  const std::time_t now = std::time(nullptr);
  char date[64];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  m.date = date;
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  m.hostname = host;
  m.cores = std::thread::hardware_concurrency();
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);)
    if (line.rfind("model name", 0) == 0) {
      m.cpu = line.substr(line.find(':') + 2);
      break;
    }
  return m;
}

std::string fixed(double value, int decimals) {
  if (!std::isfinite(value)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
}

namespace {

// "median [q1, q3]", or "–" without data.
std::string summary_cell(const Summary& s, int decimals) {
  if (s.count == 0) return "–";
  return fixed(s.median, decimals) + " [" + fixed(s.q1, decimals) + ", " + fixed(s.q3, decimals) + "]";
}

int time_decimals(double seconds) { return seconds >= 10.0 ? 2 : seconds >= 0.1 ? 3 : 4; }

using Group = std::vector<const RunResult*>;

// Results grouped by scene and planner, for runs of one kind (table or anytime).
std::map<std::pair<std::string, std::string>, Group> group_runs(const std::vector<RunResult>& results,
                                                                bool anytime) {
  std::map<std::pair<std::string, std::string>, Group> groups;
  for (const auto& r : results)
    if ((r.time_limit_s > 0.0) == anytime) groups[{r.scene, r.planner}].push_back(&r);
  return groups;
}

// Planner names (sorted by name) in registry order; variants ("BASE:NAME=VALUE...") after their base.
std::vector<std::string> registry_order(std::vector<std::string> names) {
  const auto& registry = planner_names();
  const auto rank = [&](const std::string& name) {
    const std::string base = parse_planner_variant(name).base;
    return std::find(registry.begin(), registry.end(), base) - registry.begin();
  };
  std::stable_sort(names.begin(), names.end(),
                   [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  return names;
}

// The scene's planners in registry order.
std::vector<std::string> ordered_planners(const std::map<std::pair<std::string, std::string>, Group>& groups,
                                          const std::string& scene) {
  std::vector<std::string> names;
  for (const auto& [key, group] : groups)
    if (key.first == scene) names.push_back(key.second);
  return registry_order(names);
}

std::string table1_markdown(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes) {
  const auto groups = group_runs(results, false);
  if (groups.empty()) return "";
  std::ostringstream md;
  md << "| Environment | Method | Success | No. of nodes | Path length (m) | Length / optimum | Time cost "
        "(s) | CPU "
        "time (s) |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& entry : scenes) {
    const auto planners = ordered_planners(groups, entry.scene.name);
    for (size_t i = 0; i < planners.size(); ++i) {
      const Group& g = groups.at({entry.scene.name, planners[i]});
      std::vector<double> nodes, lengths, ratios, times, cpu_times;
      size_t exact = 0;
      for (const RunResult* r : g) {
        nodes.push_back(static_cast<double>(r->nodes));
        times.push_back(r->time_s);
        cpu_times.push_back(r->cpu_time_s);
        if (!r->exact) continue;
        ++exact;
        lengths.push_back(r->path_length);
        ratios.push_back(r->path_length / r->reference_length);
      }
      std::string environment;
      if (i == 0) {
        environment = entry.scene.name + " (" + fixed(entry.scene.bounds.width(), 0) + "×" +
                      fixed(entry.scene.bounds.height(), 0) + ")<br>" +
                      std::to_string(g.front()->iteration_limit) + " iterations<br>optimum " +
                      fixed(entry.optimum, 3) + " m";
      }
      const Summary time_summary = summarize(times);
      const Summary cpu_summary = summarize(cpu_times);
      md << "| " << environment << " | " << planners[i] << " | " << exact << "/" << g.size() << " | "
         << summary_cell(summarize(nodes), 0) << " | " << summary_cell(summarize(lengths), 3) << " | "
         << summary_cell(summarize(ratios), 4) << " | "
         << summary_cell(time_summary, time_decimals(time_summary.median)) << " | "
         << summary_cell(cpu_summary, time_decimals(cpu_summary.median)) << " |\n";
    }
  }
  return md.str();
}

std::string anytime_markdown(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes) {
  const auto groups = group_runs(results, true);
  if (groups.empty()) return "";
  std::ostringstream md;
  md << "| Scene | Method |";
  for (double ratio : anytime_ratios()) md << " " << fixed(ratio, 2) << " × optimum |";
  md << " Iterations to 1.05 / 1.01 × | Setup in solve() (s) | Final length / optimum |\n| --- | --- |";
  for (size_t i = 0; i <= anytime_ratios().size() + 2; ++i) md << " --- |";
  md << "\n";
  bool any_final_only = false;
  for (const auto& entry : scenes) {
    const auto planners = ordered_planners(groups, entry.scene.name);
    for (size_t i = 0; i < planners.size(); ++i) {
      const Group& g = groups.at({entry.scene.name, planners[i]});
      const double budget = g.front()->time_limit_s;
      const std::string clock = g.front()->cpu_clock ? "CPU" : "wall";
      // A planner that never reported an intermediate solution has only its final one, stamped
      // at the end of solve(): its times are upper bounds.
      const bool final_only = std::all_of(g.begin(), g.end(), [](const RunResult* r) {
        return r->improvements.size() <= 1 &&
               (r->improvements.empty() ||
                r->improvements[0].time_s == (r->cpu_clock ? r->cpu_time_s : r->time_s));
      });
      any_final_only = any_final_only || final_only;
      md << "| " << (i == 0 ? entry.scene.name + " (budget " + fixed(budget, 2) + " s " + clock + ")" : "")
         << " | " << planners[i] << (final_only ? " †" : "") << " |";
      for (double ratio : anytime_ratios()) {
        std::vector<double> times;
        size_t reached = 0;
        for (const RunResult* r : g) {
          const auto t =
              r->exact ? time_to_reach(r->improvements, ratio * r->reference_length) : std::nullopt;
          reached += t.has_value();
          times.push_back(t.value_or(r->time_limit_s));
        }
        const Summary s = summarize(times);
        const std::string median = final_only               ? std::string("unmeasured")
                                   : 2 * reached > g.size() ? fixed(s.median, time_decimals(s.median)) + " s"
                                                            : "> " + fixed(budget, 2) + " s";
        md << " " << median << " (" << reached << "/" << g.size() << ") |";
      }
      md << " ";
      for (double ratio : {1.05, 1.01}) {
        std::vector<double> iterations;  // unreached: infinite, sorted last
        for (const RunResult* r : g)
          iterations.push_back(
              (r->exact ? iterations_to_reach(r->improvements, ratio * r->reference_length) : std::nullopt)
                  .value_or(std::numeric_limits<double>::infinity()));
        std::sort(iterations.begin(), iterations.end());
        const double m = iterations[iterations.size() / 2];
        md << (ratio == 1.05 ? "" : " / ")
           << (final_only         ? std::string("unmeasured")
               : std::isfinite(m) ? fixed(m, 0)
                                  : std::string("unreached"));
      }
      std::vector<double> setups;
      for (const RunResult* r : g) setups.push_back(r->solve_setup_s);
      md << " | " << fixed(summarize(setups).median, 4) << " |";
      std::vector<double> ratios;
      for (const RunResult* r : g)
        if (r->exact) ratios.push_back(r->path_length / r->reference_length);
      md << " " << summary_cell(summarize(ratios), 4) << " |\n";
    }
  }
  if (any_final_only)
    md << "\n† reported no intermediate solutions, only the final one at the end of solve(): its times and\n"
       << "iterations to the ratios are unmeasured (the counts of runs that reached them are still right).\n";
  return md.str();
}

// An OMPL benchmark log (the format ompl::tools::Benchmark writes and
// ompl_benchmark_statistics reads) for one experiment.
void write_ompl_log(const fs::path& file, const std::string& experiment,
                    const std::vector<const RunResult*>& runs, double time_limit_s, double total_time_s,
                    const Machine& machine, const std::string& setup) {
  std::map<std::string, Group> by_planner;
  for (const RunResult* r : runs) by_planner[r->planner].push_back(r);
  std::ofstream log(file);
  log << "OMPL version " << OMPL_MAJOR_VERSION << "." << OMPL_MINOR_VERSION << "." << OMPL_PATCH_VERSION
      << "\n"
      << "Experiment " << experiment << "\n"
      << "Running on " << (machine.hostname.empty() ? "unknown" : machine.hostname) << "\n"
      << "Starting at " << machine.date << "\n"
      << "<<<|\n"
      << setup << "|>>>\n"
      << "<<<|\n"
      << machine.cpu << " (" << machine.cores << " cores)\n|>>>\n"
      << runs.front()->seed << " is the random seed\n"
      << time_limit_s << " seconds per run\n"
      << "0 MB per run\n"
      << total_time_s << " seconds spent to collect the data\n"
      << "0 enum types\n"
      << by_planner.size() << " planners\n";
  const auto value = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("nan"); };
  std::vector<std::string> names;
  for (const auto& [name, group] : by_planner) names.push_back(name);
  for (const auto& name : registry_order(names)) {
    const Group& g = by_planner.at(name);
    log << name << "\n" << g.front()->settings.size() << " common properties\n";
    for (const auto& [key, v] : g.front()->settings) log << key << " = " << v << "\n";
    log << "12 properties for each run\n"
        << "time REAL\ncpu time REAL\nsolved BOOLEAN\napproximate solution BOOLEAN\nsolution length "
           "REAL\nlength ratio REAL\n"
        << "graph states INTEGER\niterations INTEGER\nptc evaluations INTEGER\nsetup time REAL\n"
        << "seed INTEGER\nstatus VARCHAR(64)\n"
        << g.size() << " runs\n";
    for (const RunResult* r : g) {
      std::string status = r->status;
      std::replace(status.begin(), status.end(), ';', ',');
      log << value(r->time_s) << "; " << value(r->cpu_time_s) << "; " << r->exact << "; "
          << (r->solved && !r->exact) << "; " << value(r->path_length) << "; "
          << value(r->exact ? r->path_length / r->reference_length : NAN) << "; " << r->nodes << "; "
          << r->iterations << "; " << r->ptc_evaluations << "; " << value(r->setup_time_s) << "; " << r->seed
          << "; " << status << "; \n";
    }
    log << "2 progress properties for each run\ntime REAL\nbest cost REAL\n" << g.size() << " runs\n";
    for (const RunResult* r : g) {
      for (const auto& e : r->improvements) log << value(e.time_s) << "," << value(e.cost) << ",;";
      log << "\n";
    }
    log << ".\n";
  }
  if (!log) throw std::runtime_error("cannot write '" + file.string() + "'");
}

}  // namespace

std::vector<fs::path> write_ompl_logs(const std::vector<RunResult>& results,
                                      const std::vector<SceneEntry>& scenes, const ReportSettings& o,
                                      double total_time_s, const Machine& machine) {
  const fs::path dir = fs::path(o.out_dir) / "ompl";
  fs::create_directories(dir);
  std::vector<fs::path> files;
  for (const auto& entry : scenes) {
    for (bool anytime : {false, true}) {
      std::vector<const RunResult*> runs;
      for (const auto& r : results)
        if (r.scene == entry.scene.name && (r.time_limit_s > 0.0) == anytime) runs.push_back(&r);
      if (runs.empty()) continue;
      const std::string mode = anytime ? fixed(runs.front()->time_limit_s, 2) + "s-budget"
                                       : std::to_string(runs.front()->iteration_limit) + "-iterations";
      const std::string experiment = safe_file_stem(entry.scene.name) + "-" + mode;
      const std::string setup = "scene " + entry.scene.name + " (" + entry.file + ")\n" + "goal tolerance " +
                                fixed(entry.scene.goal_tolerance, 3) + " m, goal-region optimum " +
                                fixed(entry.optimum, 4) + " m\n" + "objective: path length; " +
                                (anytime ? "time budget per run\n" : "iteration count per run\n") +
                                "command: " + o.command + "\n";
      files.push_back(dir / (experiment + ".log"));
      write_ompl_log(files.back(), experiment, runs, anytime ? runs.front()->time_limit_s : o.run_timeout_s,
                     total_time_s, machine, setup);
    }
  }
  return files;
}

std::string report_markdown(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes,
                            const ReportSettings& o, const Machine& machine, double wall_s,
                            const std::string& fig2_note) {
  std::ostringstream md;
  // Runs per scene and planner, smallest and largest, for table and anytime runs.
  const auto run_counts = [&](bool anytime) {
    size_t lo = std::numeric_limits<size_t>::max(), hi = 0;
    for (const auto& [key, group] : group_runs(results, anytime)) {
      lo = std::min(lo, group.size());
      hi = std::max(hi, group.size());
    }
    return hi == 0    ? std::string("none")
           : lo == hi ? std::to_string(hi)
                      : std::to_string(lo) + "-" + std::to_string(hi);
  };
  md << "# Table 1 and the anytime comparison, measured\n\n"
     << "- Date: " << machine.date << "\n"
     << "- Machine: " << machine.cpu << ", " << machine.cores << " cores (`nproc`), host " << machine.hostname
     << "\n"
     << "- OMPL " << OMPL_MAJOR_VERSION << "." << OMPL_MINOR_VERSION << "." << OMPL_PATCH_VERSION
     << "; each run in its own child process, " << o.jobs << " at a time\n"
     << "- Command: `" << o.command << "`\n"
     << "- Runs: " << results.size() << " (seeds per scene and planner: " << run_counts(false)
     << " in the table, " << run_counts(true) << " in the anytime runs)"
     << (wall_s > 0.0 ? ", wall time " + format_duration(wall_s) : std::string(", merged from CSV files"))
     << "\n\n"
     << "Cells are median [first quartile, third quartile] over the seeds. Path length and length /\n"
     << "optimum are over the runs that reached the goal region (Success); nodes and time over all\n"
     << "runs. The optimum is the reference shortest path (amrrt::reference_shortest_path, within\n"
     << "1e-3 of the true optimum) shortened by the goal tolerance, since planners stop on entering\n"
     << "the goal disk. Time cost is the wall-clock time of solve(), CPU time the process CPU time\n"
     << "during solve() (they differ when the machine is loaded).\n\n";
  const std::string table = table1_markdown(results, scenes);
  if (!table.empty()) md << "## Fixed iteration count (Table 1)\n\n" << table << "\n";
  const std::string anytime = anytime_markdown(results, scenes);
  if (!anytime.empty())
    md << "## Anytime: time to reach a multiple of the optimum\n\n"
       << "Median time (on the budget's clock, from the planners' intermediate solutions) until the best\n"
       << "solution is within the factor of the optimum, an unreached factor counting as the whole\n"
       << "budget; in parentheses, the runs that reached it. \"> budget\" when fewer than half did.\n\n"
       << anytime << "\n";
  if (!fig2_note.empty()) md << fig2_note << "\n";
  return md.str();
}

}  // namespace amrrt::apps
