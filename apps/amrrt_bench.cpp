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
//    and path per scene) as SVG.
// `--gbench` instead times 10000 iterations per scene of AM-RRT*, RRTstar and InformedRRTstar
// with Google Benchmark (medians over seeds).
//
// Exit codes: 0 done, 2 bad arguments or input files.

#include <benchmark/benchmark.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "amrrt/scene/input_error.hpp"
#include "amrrt/scene/scene_io.hpp"
#include "amrrt/visualization/svg.hpp"
#include "bench_paired.hpp"
#include "bench_report.hpp"
#include "bench_runner.hpp"
#include "child_process.hpp"
#include "command_line.hpp"
#include "planner_registry.hpp"

namespace {

namespace fs = std::filesystem;
using amrrt::apps::ArgumentError;
using amrrt::apps::fixed;
using amrrt::apps::format_duration;
using amrrt::apps::Job;
using amrrt::apps::RunResult;
using amrrt::apps::SceneEntry;
using amrrt::apps::write_text;

constexpr const char* kUsage = R"(usage: amrrt_bench [options]
       amrrt_bench --merge RUNS.csv... [report options]
       amrrt_bench --gbench [--scenes ...] [--planners ...] [--seeds ...] [--iterations N] [--benchmark_...]

Runs scenes x planners x seeds, each run in its own child process, and writes to --out:
runs.csv (every run), table1.md (Table 1 and the anytime table), ompl/*.log (OMPL benchmark
logs, loaded into benchmark.db by ompl_benchmark_statistics when installed) and the Fig. 2
pictures fig2*.svg (for a PNG: rsvg-convert -o fig2.png fig2.svg). Progress goes to stderr.

selection:
  --scenes A,B          scene names (resolved in %s) or .yaml paths
                        (default bug,simple,normal,obstacle,hard)
  --planners X,Y        planners of the table (default all: %s);
                        a planner with parameters is BASE:NAME=VALUE[:NAME=VALUE...], for
                        example AMRRTstar:attraction_probability=0.3:voronoi_mode=2
  --seeds S             seeds: N (1..N), A-B, or a list such as 1,4,7-9 (default 20)
  --iterations N        iterations per table run (ptc evaluations; default 10000)
  --no-table            skip the fixed-iteration runs
  --budget SECONDS      time budget of the anytime runs (default 1)
  --clock cpu|wall      clock of the budget and of the times to reach the ratios (default cpu:
                        the process CPU time, robust to other load on the machine)
  --reference-time S    time limit of each scene's reference shortest path (the optimum the
                        ratios are over), seconds on --clock (default 10); a scene whose
                        reference is cut has no optimum (a note on stderr, ratios NaN)
  --anytime-planners L  planners of the anytime runs (default AMRRTstar,AMRRTstarNoAttraction,
                        InformedRRTstar,InformedRRTstarRadius,InformedRRTstarPotential,PRRTstar,
                        RRTstar,SORRTstar,BITstar,ABITstar,AITstar, restricted to those not excluded)
  --anytime-seeds S     seeds of the anytime runs (default 10)
  --no-anytime          skip the anytime runs
  --shard I/N           run only jobs k with k mod N == I (0 <= I < N); merge the CSVs later
execution:
  --jobs N              child processes at a time (default 1; more distorts timings)
  --run-timeout SECONDS kill a run after this long and count it unsolved (default 600)
output:
  --out DIR             output directory (default bench-out)
  --table FILE          markdown report (default DIR/table1.md)
  --fig2-dir DIR        where fig2*.svg go (default DIR)
  --fig2-planners L     planners in Fig. 2 (default RRT,RRTstar,InformedRRTstar,AMRRTstar)
  --no-fig2             skip Fig. 2 (it reruns the first seed of each scene and planner)
  --paired-baseline P   compare every planner with P seed by seed (sign test) in the report
                        (default AMRRTstarNoAttraction; no section when P has no runs)
  --merge CSV...        no runs: build the reports from these CSV files (shards of a sweep);
                        scenes are found by name unless --scenes gives them
other:
  --gbench              Google Benchmark mode (other --benchmark_* flags are passed on)
  --list-planners       print each planner's parameters on the first scene and exit
  --help                print this help
)";

const std::vector<std::string> kDefaultScenes = {"bug", "simple", "normal", "obstacle", "hard"};
const std::vector<std::string> kDefaultAnytimePlanners = {"AMRRTstar",
                                                          "AMRRTstarNoAttraction",
                                                          "InformedRRTstar",
                                                          "InformedRRTstarRadius",
                                                          "InformedRRTstarPotential",
                                                          "PRRTstar",
                                                          "RRTstar",
                                                          "SORRTstar",
                                                          "BITstar",
                                                          "ABITstar",
                                                          "AITstar"};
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
  double reference_time_s = amrrt::apps::kDefaultReferenceTime;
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
  std::string paired_baseline = "AMRRTstarNoAttraction";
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
    } else if (args.is("--reference-time")) {
      o.reference_time_s = args.seconds_value();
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
    } else if (args.is("--paired-baseline")) {
      o.paired_baseline = args.value();
      amrrt::apps::require_known_planner(o.paired_baseline);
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

amrrt::apps::RunSettings run_settings(const Options& o) {
  return {o.iterations, o.budget_s, o.cpu_clock, o.jobs, o.run_timeout_s};
}

amrrt::apps::ReportSettings report_settings(const Options& o) {
  return {o.command, o.jobs, o.out_dir, o.run_timeout_s};
}

// ---- Fig. 2 ------------------------------------------------------------------------------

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
  execute(jobs, scenes, run_settings(o), [&](size_t index, const RunResult& r) { reruns[index] = r; });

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
  }
  const fs::path grid = fs::path(o.fig2_dir) / "fig2.svg";
  write_text(grid, compose_grid(rows));
  return "Fig. 2 reruns (seed of the first table run, with trees) reproduced " + std::to_string(reproduced) +
         " of " + std::to_string(compared) + " sweep runs exactly (nodes and path length).";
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

void write_reports(const std::vector<RunResult>& results, const std::vector<SceneEntry>& scenes,
                   const Options& o, double wall_s) {
  const auto machine = amrrt::apps::machine_info();
  const auto logs = write_ompl_logs(results, scenes, report_settings(o), wall_s, machine);
  if (!logs.empty() && fs::exists("/usr/bin/ompl_benchmark_statistics")) {
    const fs::path db = fs::path(o.out_dir) / "benchmark.db";
    std::error_code ignored;
    fs::remove(db, ignored);
    std::vector<std::string> argv{"/usr/bin/ompl_benchmark_statistics", "-d", db.string()};
    for (const auto& log : logs) argv.push_back(log.string());
    if (amrrt::apps::run_program(argv, (fs::path(o.out_dir) / "ompl" / "statistics.out").string()) == 0)
      std::fprintf(stderr, "wrote %s\n", db.c_str());
    else
      std::fprintf(stderr, "amrrt_bench: ompl_benchmark_statistics failed (see %s/ompl/statistics.out)\n",
                   o.out_dir.c_str());
  }
  std::string fig2_note;
  if (o.fig2 && !o.fig2_planners.empty()) fig2_note = make_fig2(results, scenes, o);
  const fs::path table = o.table_file;
  if (table.has_parent_path()) fs::create_directories(table.parent_path());
  std::string paired = amrrt::apps::paired_markdown(results, scenes, o.paired_baseline);
  if (!paired.empty()) paired = "\n" + paired;
  write_text(table,
             report_markdown(results, scenes, report_settings(o), machine, wall_s, fig2_note) + paired);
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
  execute(jobs, scenes, run_settings(o), [&](size_t index, const RunResult& r) {
    results[index] = r;
    csv << amrrt::apps::csv_row(r) << std::flush;
    ++done;
    run_time_sum += r.time_s + r.setup_time_s;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = elapsed / static_cast<double>(done) * static_cast<double>(jobs.size() - done);
    std::fprintf(stderr, "[%5zu/%zu] %s | %s, ETA %s\n", done, jobs.size(),
                 amrrt::apps::progress_line(r).c_str(), format_duration(elapsed).c_str(),
                 format_duration(eta).c_str());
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

// A scene with its reference path limited by --reference-time on --clock; a cut one is said on stderr.
SceneEntry load_entry(const std::string& name, const Options& o) {
  amrrt::StopCondition clock;
  if (o.cpu_clock) clock.clock = amrrt::apps::process_cpu_now;
  SceneEntry entry = amrrt::apps::load_scene_entry(name, AMRRT_SCENES_DIR, o.reference_time_s, clock);
  if (entry.reference_cut)
    std::fprintf(
        stderr,
        "amrrt_bench: %s: the reference path was cut at its limit of %g s (--reference-time): no optimum\n",
        entry.scene.name.c_str(), o.reference_time_s);
  return entry;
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
  for (const auto& name : names) scenes.push_back(load_entry(name, o));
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

// Google Benchmark: each repetition is one run with the next seed. Its time is the run's clock (manual
// timing: the wall time of the objective's graph and solve(), AM-RRT*'s attraction graph included), and its
// CPU time is the same span's, the timers paused outside it (the harness's space and planner set-up,
// setup(), the PlannerData export and the planner's destruction).
int run_gbench(const Options& o, const std::vector<SceneEntry>& scenes, const char* argv0) {
  for (const auto& entry : scenes)
    for (const auto& planner : o.planners) {
      const std::string name = entry.scene.name + "/" + planner + "/" + std::to_string(o.iterations) + "it";
      auto next_seed = std::make_shared<size_t>(0);
      benchmark::RegisterBenchmark(
          name.c_str(),
          [&entry, &o, planner, next_seed](benchmark::State& state) {
            for (auto _ : state) {
              state.PauseTiming();
              amrrt::apps::RunRequest request;
              request.on_run_clock = [&state](bool running) {
                if (running)
                  state.ResumeTiming();
                else
                  state.PauseTiming();
              };
              request.planner = planner;
              request.seed = o.seeds[(*next_seed)++ % o.seeds.size()];
              request.iterations = o.iterations;
              const auto r = amrrt::apps::run_planner(entry.scene, entry.world, request);
              state.ResumeTiming();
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
    for (const auto& name : options.scenes) scenes.push_back(load_entry(name, options));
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
