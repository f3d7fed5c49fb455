// amrrt_bench: the planner comparison of the paper's Table 1 and Fig. 2, measured.
//
// A sweep of scenes x planners x seeds, each run in a forked child process (so that every run
// starts from the same process state, as `amrrt_plan --seed N` does, and a planner that
// crashes or hangs costs one unsolved run, never the sweep):
//  - fixed-iteration runs (default 10000): median and IQR of nodes, path length, time, length
//    over the reference optimum, success rate -> a markdown table in the shape of Table 1;
//  - time-budget runs (default 1 s): median time to reach 1.10, 1.05, 1.02, 1.01 x the optimum
//    from the planners' intermediate solutions (unreached counts as the budget);
//  - every run as a CSV row, an OMPL benchmark log per scene and mode (for
//    ompl_benchmark_statistics / Planner Arena), and the Fig. 2 picture (each planner's tree
//    and path per scene) as SVG and PNG.
// `--gbench` instead times 10000 iterations per scene of AM-RRT*, RRTstar and InformedRRTstar
// with Google Benchmark (medians over seeds).
//
// Exit codes: 0 done, 2 bad arguments or input files.

#include <benchmark/benchmark.h>
#include <ompl/config.h>
#include <ompl/util/Console.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "amrrt/path_planning/reference_shortest_path.hpp"
#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "command_line.hpp"
#include "planner_registry.hpp"

namespace {

namespace fs = std::filesystem;
using amrrt::apps::ArgumentError;
using amrrt::apps::RunResult;
using amrrt::apps::Summary;

constexpr const char* kUsage = R"(usage: amrrt_bench [options]
       amrrt_bench --merge RUNS.csv... [report options]
       amrrt_bench --gbench [--scenes ...] [--planners ...] [--seeds ...] [--iterations N] [--benchmark_...]

Runs scenes x planners x seeds, each run in its own child process, and writes to --out:
runs.csv (every run), table1.md (Table 1 and the anytime table), ompl/*.log (OMPL benchmark
logs, loaded into benchmark.db by ompl_benchmark_statistics when installed) and the Fig. 2
pictures fig2*.svg/png. Progress goes to stderr.

selection:
  --scenes A,B          scene names (resolved in %s) or .yaml paths
                        (default bug,simple,normal,obstacle,hard)
  --planners X,Y        planners of the table (default all: %s)
  --seeds S             seeds: N (1..N), A-B, or a list such as 1,4,7-9 (default 20)
  --iterations N        iterations per table run (ptc evaluations; default 10000)
  --no-table            skip the fixed-iteration runs
  --budget SECONDS      time budget of the anytime runs (default 1)
  --clock cpu|wall      clock of the budget and of the times to reach the ratios (default cpu:
                        the process CPU time, robust to other load on the machine)
  --anytime-planners L  planners of the anytime runs (default AMRRTstar,InformedRRTstar,RRTstar,
                        SORRTstar,BITstar,ABITstar,AITstar, restricted to those not excluded)
  --anytime-seeds S     seeds of the anytime runs (default 10)
  --no-anytime          skip the anytime runs
  --shard I/N           run only jobs k with k mod N == I (0 <= I < N); merge the CSVs later
execution:
  --jobs N              child processes at a time (default 1; more distorts timings)
  --run-timeout SECONDS kill a run after this long and count it unsolved (default 600)
output:
  --out DIR             output directory (default bench-out)
  --table FILE          markdown report (default DIR/table1.md)
  --fig2-dir DIR        where fig2*.svg/png go (default DIR)
  --fig2-planners L     planners in Fig. 2 (default RRT,RRTstar,InformedRRTstar,AMRRTstar)
  --no-fig2             skip Fig. 2 (it reruns the first seed of each scene and planner)
  --merge CSV...        no runs: build the reports from these CSV files (shards of a sweep);
                        scenes are found by name unless --scenes gives them
other:
  --gbench              Google Benchmark mode (other --benchmark_* flags are passed on)
  --list-planners       print each planner's parameters on the first scene and exit
  --help                print this help
)";

const std::vector<std::string> kDefaultScenes = {"bug", "simple", "normal", "obstacle", "hard"};
const std::vector<std::string> kDefaultAnytimePlanners = {
    "AMRRTstar", "InformedRRTstar", "RRTstar", "SORRTstar", "BITstar", "ABITstar", "AITstar"};
const std::vector<std::string> kDefaultFig2Planners = {"RRT", "RRTstar", "InformedRRTstar", "AMRRTstar"};
const std::vector<std::string> kDefaultGbenchPlanners = {"AMRRTstar", "RRTstar", "InformedRRTstar"};

struct Options {
  std::vector<std::string> scenes = kDefaultScenes;
  std::vector<std::string> planners = amrrt::apps::planner_names();
  std::optional<std::vector<std::string>> anytime_planners;
  std::vector<std::string> fig2_planners = kDefaultFig2Planners;
  std::vector<std::uint32_t> seeds = amrrt::apps::parse_seed_set("20", "--seeds");
  std::vector<std::uint32_t> anytime_seeds = amrrt::apps::parse_seed_set("10", "--anytime-seeds");
  unsigned iterations = 10000;
  double budget_s = 1.0;
  bool cpu_clock = true;
  bool table = true;
  bool anytime = true;
  bool fig2 = true;
  bool planners_given = false;
  bool scenes_given = false;
  amrrt::apps::Shard shard;
  unsigned jobs = 1;
  double run_timeout_s = 600.0;
  std::string out_dir = "bench-out";
  std::string table_file;
  std::string fig2_dir;
  std::vector<std::string> merge_csvs;
  bool merge = false;
  bool gbench = false;
  std::vector<std::string> gbench_args;
  bool list_planners = false;
  std::string command;  // the command line, shell-quoted, for the reports
};

std::string join(const std::vector<std::string>& items, const std::string& separator = ", ") {
  std::string s;
  for (const auto& item : items) s += (s.empty() ? "" : separator) + item;
  return s;
}

std::string shell_quote(const std::string& arg) {
  if (!arg.empty() &&
      arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=,:+") ==
          std::string::npos)
    return arg;
  std::string s = "'";
  for (char c : arg) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

std::vector<std::string> planner_list(amrrt::apps::CommandLine& args) {
  auto names = args.list_value();
  for (const auto& name : names) amrrt::apps::require_known_planner(name);
  return names;
}

std::string usage() {
  std::string text = kUsage;
  text.replace(text.find("%s"), 2, AMRRT_SCENES_DIR);
  return text.replace(text.find("%s"), 2, join(amrrt::apps::planner_names(), ","));
}

Options parse_arguments(amrrt::apps::CommandLine& args) {
  Options o;
  while (args.next()) {
    if (args.is("--scenes")) {
      o.scenes = args.list_value();
      o.scenes_given = true;
    } else if (args.is("--planners")) {
      o.planners = planner_list(args);
      o.planners_given = true;
    } else if (args.is("--anytime-planners")) {
      o.anytime_planners = planner_list(args);
    } else if (args.is("--fig2-planners")) {
      o.fig2_planners = planner_list(args);
    } else if (args.is("--seeds")) {
      o.seeds = args.seed_set_value();
    } else if (args.is("--anytime-seeds")) {
      o.anytime_seeds = args.seed_set_value();
    } else if (args.is("--iterations")) {
      o.iterations = static_cast<unsigned>(args.unsigned_value(1, 4'000'000'000u));
    } else if (args.is("--budget")) {
      o.budget_s = args.seconds_value();
    } else if (args.is("--clock")) {
      o.cpu_clock = args.choice_value({"cpu", "wall"}) == "cpu";
    } else if (args.is("--no-table")) {
      o.table = false;
    } else if (args.is("--no-anytime")) {
      o.anytime = false;
    } else if (args.is("--no-fig2")) {
      o.fig2 = false;
    } else if (args.is("--shard")) {
      o.shard = amrrt::apps::parse_shard(args.value(), args.argument());
    } else if (args.is("--jobs")) {
      o.jobs = static_cast<unsigned>(args.unsigned_value(1, 256));
    } else if (args.is("--run-timeout")) {
      o.run_timeout_s = args.seconds_value();
    } else if (args.is("--out")) {
      o.out_dir = args.value();
    } else if (args.is("--table")) {
      o.table_file = args.value();
    } else if (args.is("--fig2-dir")) {
      o.fig2_dir = args.value();
    } else if (args.is("--merge")) {
      o.merge = true;
    } else if (args.is("--gbench")) {
      o.gbench = true;
    } else if (args.starts_with("--benchmark_")) {
      o.gbench_args.push_back(args.argument());
    } else if (args.is("--list-planners")) {
      o.list_planners = true;
    } else {
      args.collect_positional();
    }
  }
  if (!o.merge && !args.positionals().empty())
    throw ArgumentError("unexpected argument '" + args.positionals().front() +
                        "' (CSV files follow --merge)");
  o.merge_csvs = args.positionals();
  if (o.merge && o.merge_csvs.empty()) throw ArgumentError("--merge: no CSV files given");
  if (!o.gbench && !o.gbench_args.empty())
    throw ArgumentError("'" + o.gbench_args.front() + "' is a Google Benchmark flag: it needs --gbench");
  if (o.gbench && !o.planners_given) o.planners = kDefaultGbenchPlanners;
  if (!o.anytime_planners) {
    o.anytime_planners.emplace();
    for (const auto& name : kDefaultAnytimePlanners)
      if (!o.planners_given || std::count(o.planners.begin(), o.planners.end(), name))
        o.anytime_planners->push_back(name);
  }
  if (o.table_file.empty()) o.table_file = (fs::path(o.out_dir) / "table1.md").string();
  if (o.fig2_dir.empty()) o.fig2_dir = o.out_dir;
  return o;
}

// ---- scenes ------------------------------------------------------------------------------

struct SceneEntry {
  std::string file;
  amrrt::Scene scene;
  std::shared_ptr<const amrrt::CollisionWorld> world;
  double optimum = std::numeric_limits<double>::quiet_NaN();  // goal-region optimum, metres
  std::vector<amrrt::Vec2> reference_path;                    // to the goal point
  double reference_to_goal = std::numeric_limits<double>::quiet_NaN();
};

std::string scene_file(const std::string& name_or_path) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  return is_path ? name_or_path : (fs::path(AMRRT_SCENES_DIR) / (name_or_path + ".yaml")).string();
}

SceneEntry load_scene_entry(const std::string& name_or_path) {
  SceneEntry e;
  e.file = scene_file(name_or_path);
  e.scene = amrrt::load_scene(e.file);
  e.world = std::make_shared<const amrrt::CollisionWorld>(e.scene);
  if (e.scene.robot.is_disk()) {
    const auto reference = amrrt::reference_shortest_path(e.scene, *e.world);
    if (reference.found) {
      e.reference_path = reference.waypoints;
      e.reference_to_goal = reference.length;
      e.optimum = amrrt::apps::goal_region_optimum(reference.length, e.scene.goal_tolerance);
    }
  }
  return e;
}

// ---- running: one child process per run --------------------------------------------------

struct Job {
  std::size_t scene = 0;
  std::string planner;
  std::uint32_t seed = 1;
  bool anytime = false;  // time budget instead of iterations
  bool tree = false;     // collect the tree (Fig. 2 reruns)
};

RunResult failed_result(const Job& job, const SceneEntry& entry, const Options& o, const std::string& status,
                        const std::string& error) {
  RunResult r;
  r.scene = entry.scene.name;
  r.planner = job.planner;
  r.seed = job.seed;
  r.iteration_limit = job.anytime ? 0 : o.iterations;
  r.time_limit_s = job.anytime ? o.budget_s : 0.0;
  r.cpu_clock = job.anytime && o.cpu_clock;
  r.status = status;
  r.error = error;
  r.path_length = r.path_cost = std::numeric_limits<double>::quiet_NaN();
  r.reference_length = entry.optimum;
  return r;
}

struct RunningChild {
  std::size_t job = 0;
  pid_t pid = 0;
  std::string result_file;
  std::chrono::steady_clock::time_point started;
  bool killed = false;
};

// Runs the jobs, at most o.jobs at a time, calling on_done(job index, result) in completion order.
void execute(const std::vector<Job>& jobs, const std::vector<SceneEntry>& scenes, const Options& o,
             const std::function<void(std::size_t, const RunResult&)>& on_done) {
  const fs::path tmp_dir = fs::temp_directory_path();
  std::vector<RunningChild> running;
  std::size_t next = 0;
  std::cout.flush();
  std::fflush(nullptr);  // nothing buffered may be written twice by a child
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && running.size() < o.jobs) {
      const Job& job = jobs[next];
      const SceneEntry& entry = scenes[job.scene];
      RunningChild child;
      child.job = next;
      child.result_file =
          (tmp_dir / ("amrrt_bench-" + std::to_string(getpid()) + "-" + std::to_string(next) + ".json"))
              .string();
      child.started = std::chrono::steady_clock::now();
      child.pid = fork();
      if (child.pid < 0) {
        on_done(next, failed_result(job, entry, o, "error", "fork failed"));
        ++next;
        continue;
      }
      if (child.pid == 0) {
        int code = 0;
        try {
          amrrt::apps::RunRequest request;
          request.planner = job.planner;
          request.seed = job.seed;
          request.iterations = job.anytime ? 0 : o.iterations;
          request.time_limit_s = job.anytime ? o.budget_s : 0.0;
          request.cpu_clock = job.anytime && o.cpu_clock;
          request.collect_tree = job.tree;
          auto result = amrrt::apps::run_planner(entry.scene, entry.world, request);
          result.reference_length = entry.optimum;
          std::ofstream out(child.result_file);
          out << amrrt::apps::run_result_json(result, job.tree, -1);
          code = out ? 0 : 4;
        } catch (const std::exception& e) {
          std::fprintf(stderr, "amrrt_bench: run failed: %s\n", e.what());
          code = 3;
        }
        std::fflush(nullptr);
        _exit(code);
      }
      running.push_back(child);
      ++next;
    }
    int status = 0;
    const pid_t done = waitpid(-1, &status, WNOHANG);
    if (done <= 0) {
      const auto now = std::chrono::steady_clock::now();
      for (auto& child : running)
        if (!child.killed && std::chrono::duration<double>(now - child.started).count() > o.run_timeout_s) {
          kill(child.pid, SIGKILL);
          child.killed = true;
        }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    const auto it =
        std::find_if(running.begin(), running.end(), [&](const RunningChild& c) { return c.pid == done; });
    if (it == running.end()) continue;
    const Job& job = jobs[it->job];
    const SceneEntry& entry = scenes[job.scene];
    RunResult result;
    if (it->killed) {
      result = failed_result(job, entry, o, "crashed",
                             "killed after the run timeout of " + std::to_string(o.run_timeout_s) + " s");
    } else if (WIFSIGNALED(status)) {
      result = failed_result(job, entry, o, "crashed",
                             std::string("killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
                                 strsignal(WTERMSIG(status)) + ")");
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      result = failed_result(job, entry, o, "error",
                             "run process exited with status " + std::to_string(WEXITSTATUS(status)));
    } else {
      std::ifstream in(it->result_file);
      std::stringstream text;
      text << in.rdbuf();
      try {
        result = amrrt::apps::parse_run_result_json(text.str(), it->result_file);
      } catch (const ArgumentError& e) {
        result = failed_result(job, entry, o, "error", e.what());
      }
    }
    std::error_code ignored;
    fs::remove(it->result_file, ignored);
    const std::size_t index = it->job;
    running.erase(it);
    on_done(index, result);
  }
}

std::string format_duration(double seconds) {
  char buffer[32];
  const auto s = static_cast<long>(std::lround(seconds));
  if (s >= 3600)
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  return buffer;
}

// ---- reports -----------------------------------------------------------------------------

struct Machine {
  std::string date, hostname, cpu;
  unsigned cores = 0;
};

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

std::vector<std::string> ordered_planners(const std::map<std::pair<std::string, std::string>, Group>& groups,
                                          const std::string& scene) {
  std::vector<std::string> names;
  for (const auto& name : amrrt::apps::planner_names())
    if (groups.count({scene, name})) names.push_back(name);
  return names;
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
      const Summary time_summary = amrrt::apps::summarize(times);
      const Summary cpu_summary = amrrt::apps::summarize(cpu_times);
      md << "| " << environment << " | " << planners[i] << " | " << exact << "/" << g.size() << " | "
         << summary_cell(amrrt::apps::summarize(nodes), 0) << " | "
         << summary_cell(amrrt::apps::summarize(lengths), 3) << " | "
         << summary_cell(amrrt::apps::summarize(ratios), 4) << " | "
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
  for (double ratio : amrrt::apps::anytime_ratios()) md << " " << fixed(ratio, 2) << " × optimum |";
  md << " Final length / optimum |\n| --- | --- |";
  for (size_t i = 0; i <= amrrt::apps::anytime_ratios().size(); ++i) md << " --- |";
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
      for (double ratio : amrrt::apps::anytime_ratios()) {
        std::vector<double> times;
        size_t reached = 0;
        for (const RunResult* r : g) {
          const auto t = r->exact ? amrrt::apps::time_to_reach(r->improvements, ratio * r->reference_length)
                                  : std::nullopt;
          reached += t.has_value();
          times.push_back(t.value_or(r->time_limit_s));
        }
        const Summary s = amrrt::apps::summarize(times);
        const std::string median = 2 * reached > g.size() ? fixed(s.median, time_decimals(s.median)) + " s"
                                                          : "> " + fixed(budget, 2) + " s";
        md << " " << median << " (" << reached << "/" << g.size() << ") |";
      }
      std::vector<double> ratios;
      for (const RunResult* r : g)
        if (r->exact) ratios.push_back(r->path_length / r->reference_length);
      md << " " << summary_cell(amrrt::apps::summarize(ratios), 4) << " |\n";
    }
  }
  if (any_final_only)
    md << "\n† reported no intermediate solutions: only the final one, stamped at the end of solve(), so\n"
       << "these times are upper bounds.\n";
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
  for (const auto& name : amrrt::apps::planner_names()) {
    if (!by_planner.count(name)) continue;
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

std::vector<fs::path> write_ompl_logs(const std::vector<RunResult>& results,
                                      const std::vector<SceneEntry>& scenes, const Options& o,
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
      const std::string experiment = amrrt::safe_file_stem(entry.scene.name) + "-" + mode;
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

// Fig. 2: one panel per scene and planner; rows are scenes, columns planners.
struct Panel {
  std::string svg;  // a complete SVG document
  double width = 0.0, height = 0.0;
};

Panel draw_panel(const SceneEntry& entry, const RunResult& r) {
  using amrrt::SvgStyle;
  const double ppm = 320.0 / std::max(entry.scene.bounds.width(), entry.scene.bounds.height());
  amrrt::SvgCanvas canvas(entry.scene.bounds, ppm, 26.0);
  canvas.draw_scene(entry.scene);
  canvas.draw_tree(r.tree, SvgStyle::line("#b4b4b4", 0.5));
  if (!entry.reference_path.empty())
    canvas.draw_path(entry.reference_path, SvgStyle::line("#2563eb", 1.6, "6 4"), "",
                     amrrt::SvgLayer::Reference);
  std::vector<amrrt::Vec2> path;
  for (const auto& p : r.path) path.push_back(p.position());
  if (r.solved) canvas.draw_path(path, SvgStyle::line("#dc2626", 2.2));
  const std::string title = entry.scene.name + " · " + r.planner + ": " +
                            (r.exact ? fixed(r.path_length, 2) + " m" : std::string("no solution")) + ", " +
                            std::to_string(r.nodes) + " nodes";
  canvas.draw_text({entry.scene.bounds.min.x(), entry.scene.bounds.max.y() + 8.0 / ppm}, title, 13.0);
  return {canvas.str(), canvas.width_px(), canvas.height_px()};
}

// Nests panel documents into one SVG; element ids are prefixed per panel to stay unique.
std::string compose_grid(const std::vector<std::vector<Panel>>& rows) {
  std::vector<double> column_width, row_height;
  for (const auto& row : rows) {
    row_height.push_back(0.0);
    for (size_t c = 0; c < row.size(); ++c) {
      if (column_width.size() <= c) column_width.push_back(0.0);
      column_width[c] = std::max(column_width[c], row[c].width);
      row_height.back() = std::max(row_height.back(), row[c].height);
    }
  }
  double width = 0.0, height = 0.0;
  for (double w : column_width) width += w;
  for (double h : row_height) height += h;
  std::ostringstream svg;
  svg << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
      << width << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << " " << height
      << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  double y = 0.0;
  for (size_t r = 0; r < rows.size(); ++r) {
    double x = 0.0;
    for (size_t c = 0; c < rows[r].size(); ++c) {
      std::string panel = rows[r][c].svg;
      panel = panel.substr(panel.find("<svg"));
      const std::string prefix = "p" + std::to_string(r) + "_" + std::to_string(c) + "-";
      for (const auto& [from, to] : {std::pair<std::string, std::string>{"id=\"", "id=\"" + prefix},
                                     std::pair<std::string, std::string>{"url(#", "url(#" + prefix}})
        for (size_t at = panel.find(from); at != std::string::npos; at = panel.find(from, at + to.size()))
          panel.replace(at, from.size(), to);
      svg << "<g transform=\"translate(" << x << "," << y << ")\">\n" << panel << "</g>\n";
      x += column_width[c];
    }
    y += row_height[r];
  }
  svg << "</svg>\n";
  return svg.str();
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw std::runtime_error("cannot write '" + file.string() + "'");
}

// SVG -> PNG with rsvg-convert; a missing converter only loses the PNG.
void write_png(const fs::path& svg) {
  fs::path png = svg;
  png.replace_extension(".png");
  const std::string command =
      "rsvg-convert -o " + shell_quote(png.string()) + " " + shell_quote(svg.string());
  if (std::system(command.c_str()) != 0)
    std::fprintf(stderr, "amrrt_bench: could not convert %s to PNG\n", svg.c_str());
}

// Reruns the first seed of each scene and Fig. 2 planner with its tree (runs are
// deterministic, so the path is the sweep's) and writes fig2_<scene>.svg and fig2.svg.
// Returns a note on whether the reruns reproduced the sweep's lengths.
std::string make_fig2(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes,
                      const Options& o) {
  std::vector<Job> jobs;
  for (size_t s = 0; s < scenes.size(); ++s)
    for (const auto& planner : o.fig2_planners) {
      std::optional<std::uint32_t> seed;
      for (const auto& r : results)
        if (r.scene == scenes[s].scene.name && r.planner == planner && r.time_limit_s == 0.0 &&
            r.iteration_limit == o.iterations)
          seed = std::min(seed.value_or(r.seed), r.seed);
      jobs.push_back({s, planner, seed.value_or(o.seeds.front()), false, true});
    }
  std::vector<RunResult> reruns(jobs.size());
  std::fprintf(stderr, "fig2: rerunning %zu runs with their trees\n", jobs.size());
  execute(jobs, scenes, o, [&](size_t index, const RunResult& r) { reruns[index] = r; });

  size_t compared = 0, reproduced = 0;
  for (size_t i = 0; i < jobs.size(); ++i)
    for (const auto& r : results)
      if (r.scene == reruns[i].scene && r.planner == reruns[i].planner && r.seed == reruns[i].seed &&
          r.time_limit_s == 0.0 && r.iteration_limit == o.iterations) {
        ++compared;
        reproduced += (r.exact == reruns[i].exact && r.nodes == reruns[i].nodes &&
                       (!r.exact || r.path_length == reruns[i].path_length));
      }

  fs::create_directories(o.fig2_dir);
  std::vector<std::vector<Panel>> rows;
  for (size_t s = 0; s < scenes.size(); ++s) {
    rows.emplace_back();
    for (size_t i = 0; i < jobs.size(); ++i)
      if (jobs[i].scene == s) rows.back().push_back(draw_panel(scenes[s], reruns[i]));
    const fs::path file =
        fs::path(o.fig2_dir) / ("fig2_" + amrrt::safe_file_stem(scenes[s].scene.name) + ".svg");
    write_text(file, compose_grid({rows.back()}));
    write_png(file);
  }
  const fs::path grid = fs::path(o.fig2_dir) / "fig2.svg";
  write_text(grid, compose_grid(rows));
  write_png(grid);
  return "Fig. 2 reruns (seed of the first table run, with trees) reproduced " + std::to_string(reproduced) +
         " of " + std::to_string(compared) + " sweep runs exactly (nodes and path length).";
}

std::string report_markdown(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes,
                            const Options& o, const Machine& machine, double wall_s,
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

// ---- modes -------------------------------------------------------------------------------

std::vector<Job> sweep_jobs(const std::vector<SceneEntry>& scenes, const Options& o) {
  std::vector<Job> all;
  for (size_t s = 0; s < scenes.size(); ++s) {
    if (o.table)
      for (const auto& planner : o.planners)
        for (auto seed : o.seeds) all.push_back({s, planner, seed, false, false});
    if (o.anytime)
      for (const auto& planner : *o.anytime_planners)
        for (auto seed : o.anytime_seeds) all.push_back({s, planner, seed, true, false});
  }
  std::vector<Job> mine;
  for (size_t k = 0; k < all.size(); ++k)
    if (o.shard.contains(k)) mine.push_back(all[k]);
  return mine;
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

void write_reports(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes,
                   const Options& o, double wall_s) {
  const Machine machine = machine_info();
  const auto logs = write_ompl_logs(results, scenes, o, wall_s, machine);
  if (!logs.empty() && fs::exists("/usr/bin/ompl_benchmark_statistics")) {
    const fs::path db = fs::path(o.out_dir) / "benchmark.db";
    std::error_code ignored;
    fs::remove(db, ignored);
    std::string command = "/usr/bin/ompl_benchmark_statistics -d " + shell_quote(db.string());
    for (const auto& log : logs) command += " " + shell_quote(log.string());
    command += " > " + shell_quote((fs::path(o.out_dir) / "ompl" / "statistics.out").string()) + " 2>&1";
    if (std::system(command.c_str()) == 0)
      std::fprintf(stderr, "wrote %s\n", db.c_str());
    else
      std::fprintf(stderr, "amrrt_bench: ompl_benchmark_statistics failed (see %s/ompl/statistics.out)\n",
                   o.out_dir.c_str());
  }
  std::string fig2_note;
  if (o.fig2 && !o.fig2_planners.empty()) fig2_note = make_fig2(results, scenes, o);
  const fs::path table = o.table_file;
  if (table.has_parent_path()) fs::create_directories(table.parent_path());
  write_text(table, report_markdown(results, scenes, o, machine, wall_s, fig2_note));
  std::fprintf(stderr, "wrote %s\n", table.c_str());
}

int run_sweep(const Options& o, const std::vector<SceneEntry>& scenes) {
  const auto jobs = sweep_jobs(scenes, o);
  fs::create_directories(o.out_dir);
  const std::string csv_name = o.shard.count > 1 ? "runs-shard-" + std::to_string(o.shard.index) + "-of-" +
                                                       std::to_string(o.shard.count) + ".csv"
                                                 : "runs.csv";
  const fs::path csv_file = fs::path(o.out_dir) / csv_name;
  std::ofstream csv(csv_file);
  csv << amrrt::apps::csv_header();
  if (!csv) throw std::runtime_error("cannot write '" + csv_file.string() + "'");
  std::fprintf(stderr, "amrrt_bench: %zu runs (shard %zu/%zu), %u at a time; CSV: %s\n", jobs.size(),
               o.shard.index, o.shard.count, o.jobs, csv_file.c_str());

  std::vector<RunResult> results(jobs.size());
  const auto start = std::chrono::steady_clock::now();
  size_t done = 0;
  double run_time_sum = 0.0;
  execute(jobs, scenes, o, [&](size_t index, const RunResult& r) {
    results[index] = r;
    csv << amrrt::apps::csv_row(r) << std::flush;
    ++done;
    run_time_sum += r.time_s + r.setup_time_s;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = elapsed / static_cast<double>(done) * static_cast<double>(jobs.size() - done);
    std::fprintf(stderr, "[%5zu/%zu] %s | %s, ETA %s\n", done, jobs.size(), progress_line(r).c_str(),
                 format_duration(elapsed).c_str(), format_duration(eta).c_str());
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(
      stderr,
      "amrrt_bench: %zu runs in %.1f s wall, %u at a time; their setup()+solve() wall times sum to %.1f s\n",
      jobs.size(), wall, o.jobs, run_time_sum);
  if (o.shard.count > 1) {
    std::fprintf(stderr, "amrrt_bench: shard done; build the reports with --merge %s/runs-shard-*.csv\n",
                 o.out_dir.c_str());
    return 0;
  }
  write_reports(results, scenes, o, wall);
  return 0;
}

int run_merge(Options o) {
  std::vector<RunResult> results;
  for (const auto& file : o.merge_csvs) {
    std::ifstream in(file);
    if (!in) throw ArgumentError("--merge: cannot read '" + file + "'");
    std::stringstream text;
    text << in.rdbuf();
    auto part = amrrt::apps::parse_csv(text.str(), file);
    results.insert(results.end(), part.begin(), part.end());
  }
  if (results.empty()) throw ArgumentError("--merge: the CSV files hold no runs");
  // The runs' scenes, by name from the scenes directory unless --scenes names them.
  std::vector<std::string> names = o.scenes;
  if (!o.scenes_given) {
    names.clear();
    for (const auto& r : results)
      if (std::find(names.begin(), names.end(), r.scene) == names.end()) names.push_back(r.scene);
  }
  std::vector<SceneEntry> scenes;
  for (const auto& name : names) scenes.push_back(load_scene_entry(name));
  for (const auto& r : results)
    if (std::none_of(scenes.begin(), scenes.end(),
                     [&](const SceneEntry& e) { return e.scene.name == r.scene; }))
      throw ArgumentError("--merge: runs of scene '" + r.scene + "' but no such scene given (use --scenes)");
  // Fig. 2 reruns use the sweep's iteration count and first seed.
  for (const auto& r : results)
    if (r.iteration_limit > 0) {
      o.iterations = r.iteration_limit;
      break;
    }
  std::set<std::uint32_t> seeds;
  for (const auto& r : results) seeds.insert(r.seed);
  o.seeds.assign(seeds.begin(), seeds.end());
  for (const auto& r : results)
    if (r.time_limit_s > 0.0) {
      o.budget_s = r.time_limit_s;
      break;
    }
  write_reports(results, scenes, o, 0.0);
  return 0;
}

int run_list_planners(const Options& o, const std::vector<SceneEntry>& scenes) {
  for (const auto& planner : o.planners) {
    amrrt::apps::RunRequest request;
    request.planner = planner;
    request.iterations = 1;
    const auto r = amrrt::apps::run_planner(scenes.front().scene, scenes.front().world, request);
    std::printf("%s (after setup() on %s):\n", planner.c_str(), scenes.front().scene.name.c_str());
    for (const auto& [name, value] : r.settings) std::printf("  %s = %s\n", name.c_str(), value.c_str());
  }
  return 0;
}

double gbench_q1(const std::vector<double>& v) { return amrrt::apps::summarize(v).q1; }
double gbench_q3(const std::vector<double>& v) { return amrrt::apps::summarize(v).q3; }

// Google Benchmark: each repetition is one run (setup excluded via manual timing) with the next seed.
int run_gbench(const Options& o, const std::vector<SceneEntry>& scenes, const char* argv0) {
  for (const auto& entry : scenes)
    for (const auto& planner : o.planners) {
      const std::string name = entry.scene.name + "/" + planner + "/" + std::to_string(o.iterations) + "it";
      auto next_seed = std::make_shared<size_t>(0);
      benchmark::RegisterBenchmark(
          name.c_str(),
          [&entry, &o, planner, next_seed](benchmark::State& state) {
            for (auto _ : state) {
              amrrt::apps::RunRequest request;
              request.planner = planner;
              request.seed = o.seeds[(*next_seed)++ % o.seeds.size()];
              request.iterations = o.iterations;
              const auto r = amrrt::apps::run_planner(entry.scene, entry.world, request);
              state.SetIterationTime(r.time_s);
              state.counters["nodes"] = static_cast<double>(r.nodes);
              state.counters["exact"] = r.exact ? 1.0 : 0.0;
              state.counters["length_ratio"] = r.exact ? r.path_length / entry.optimum : NAN;
            }
          })
          ->Iterations(1)
          ->Repetitions(static_cast<int>(o.seeds.size()))
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond)
          ->ComputeStatistics("q1", gbench_q1)
          ->ComputeStatistics("q3", gbench_q3)
          ->ReportAggregatesOnly(true);
    }
  std::vector<std::string> args = {argv0};
  args.insert(args.end(), o.gbench_args.begin(), o.gbench_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  int argc = static_cast<int>(argv.size());
  benchmark::Initialize(&argc, argv.data());
  if (benchmark::ReportUnrecognizedArguments(argc, argv.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options = amrrt::apps::parse_command_line(argc, argv, "amrrt_bench", usage(), parse_arguments);
  for (int i = 0; i < argc; ++i) options.command += (i ? " " : "") + shell_quote(i ? argv[i] : "amrrt_bench");
  try {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    if (options.merge) return run_merge(options);
    std::vector<SceneEntry> scenes;
    for (const auto& name : options.scenes) scenes.push_back(load_scene_entry(name));
    if (options.list_planners) return run_list_planners(options, scenes);
    if (options.gbench) return run_gbench(options, scenes, argv[0]);
    return run_sweep(options, scenes);
  } catch (const ArgumentError& e) {  // unreadable or inconsistent --merge files show only now
    std::fprintf(stderr, "amrrt_bench: %s\n(see amrrt_bench --help)\n", e.what());
  } catch (const amrrt::InputError& e) {
    std::fprintf(stderr, "amrrt_bench: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "amrrt_bench: %s\n", e.what());
  }
  return 2;
}
