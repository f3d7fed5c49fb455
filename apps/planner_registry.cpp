#include "planner_registry.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/ABITstar.h>
#include <ompl/geometric/planners/informedtrees/AITstar.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRT.h>
#include <ompl/geometric/planners/rrt/RRTsharp.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/geometric/planners/rrt/SORRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <functional>
#include <limits>
#include <map>

#include "amrrt/path_planning/amrrt_star.hpp"
#include "amrrt/path_planning/ompl_validity.hpp"
#include "amrrt/path_planning/potential_sampler.hpp"
#include "amrrt/path_planning/prrt_star.hpp"

namespace amrrt::apps {

namespace ob = ompl::base;
namespace og = ompl::geometric;

StopCondition::Clock::time_point process_cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return StopCondition::Clock::time_point(std::chrono::seconds(t.tv_sec) +
                                          std::chrono::nanoseconds(t.tv_nsec));
}

namespace {

using PlannerFactory = std::function<ob::PlannerPtr(const ob::SpaceInformationPtr&,
                                                    const std::shared_ptr<const CollisionWorld>&)>;

const std::vector<std::pair<std::string, PlannerFactory>>& registry() {
  static const std::vector<std::pair<std::string, PlannerFactory>> planners = {
      {"RRT", [](const auto& si, const auto&) { return std::make_shared<og::RRT>(si); }},
      {"RRTstar", [](const auto& si, const auto&) { return std::make_shared<og::RRTstar>(si); }},
      {"InformedRRTstar",
       [](const auto& si, const auto&) { return std::make_shared<og::InformedRRTstar>(si); }},
      {"AMRRTstar", [](const auto& si, const auto& world) { return std::make_shared<AMRRTstar>(si, world); }},
      {"SORRTstar", [](const auto& si, const auto&) { return std::make_shared<og::SORRTstar>(si); }},
      {"RRTsharp", [](const auto& si, const auto&) { return std::make_shared<og::RRTsharp>(si); }},
      {"BITstar",
       [](const auto& si, const auto&) {
         auto planner = std::make_shared<og::BITstar>(si);
         planner->setUseKNearest(false);  // else it renames itself kBITstar
         return planner;
       }},
      {"ABITstar",
       [](const auto& si, const auto&) {
         auto planner = std::make_shared<og::ABITstar>(si);
         planner->setUseKNearest(false);  // else it renames itself kABITstar
         return planner;
       }},
      {"AITstar", [](const auto& si, const auto&) { return std::make_shared<og::AITstar>(si); }},
      // Ablations of the neighbourhood rule: AM-RRT* with OMPL's k-nearest neighbours (the
      // default of RRTstar and InformedRRTstar), and Informed RRT* with its radius rule.
      {"AMRRTstarKNN",
       [](const auto& si, const auto& world) {
         auto planner = std::make_shared<AMRRTstar>(si, world);
         planner->setKNearest(true);
         planner->setName("AMRRTstarKNN");
         return planner;
       }},
      {"InformedRRTstarRadius",
       [](const auto& si, const auto&) {
         auto planner = std::make_shared<og::InformedRRTstar>(si);
         planner->setKNearest(false);
         planner->setName("InformedRRTstarRadius");
         return planner;
       }},
      // Baselines that separate the attraction from the rest of AM-RRT*: AM-RRT* with the
      // attraction off (same loop), OMPL's Informed RRT* sampling through AM-RRT*'s potential
      // sampler (the objective is installed by run_planner, see uses_potential_objective), and
      // P-RRT* (Qureshi & Ayaz 2016), the potential-field RRT* the paper cites.
      {"AMRRTstarNoAttraction",
       [](const auto& si, const auto& world) {
         auto planner = std::make_shared<AMRRTstar>(si, world);
         planner->params().setParam("attraction_probability", "0");
         planner->setName("AMRRTstarNoAttraction");
         return planner;
       }},
      {"InformedRRTstarPotential",
       [](const auto& si, const auto&) {
         auto planner = std::make_shared<og::InformedRRTstar>(si);
         planner->setName("InformedRRTstarPotential");
         return planner;
       }},
      {"PRRTstar", [](const auto& si, const auto&) { return std::make_shared<PRRTstar>(si); }},
  };
  return planners;
}

bool uses_potential_objective(const std::string& base) { return base == "InformedRRTstarPotential"; }

const PlannerFactory& factory(const std::string& name) {
  require_known_planner(name);
  const auto& planners = registry();
  return std::find_if(planners.begin(), planners.end(), [&](const auto& p) { return p.first == name; })
      ->second;
}

// Seeds OMPL's seed generator. Every RNG a run uses is created after this call, so the
// "random number generation already started" error OMPL prints on a second call in one
// process does not apply; it is silenced for the duration of the call only.
void seed_ompl(std::uint32_t seed) {
  const auto level = ompl::msg::getLogLevel();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
  ompl::msg::setLogLevel(level);
}

double planar_length(const std::vector<Pose2>& path) {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i].position() - path[i - 1].position()).norm();
  return length;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// CPU time of this process, seconds (a run's process plans on one thread).
double process_cpu_seconds() {
  return std::chrono::duration<double>(process_cpu_now().time_since_epoch()).count();
}

// The planner's own iteration counter, if it publishes one as a progress property.
std::optional<std::uint64_t> planner_iterations(const ob::Planner& planner) {
  const auto& properties = planner.getPlannerProgressProperties();
  const auto it = properties.find("iterations INTEGER");
  if (it == properties.end()) return std::nullopt;
  try {
    return std::stoull(it->second());
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Seconds of setup the planner did inside solve() (AM-RRT*'s attraction graph), its progress
// property "setup time REAL"; 0 for planners without one.
double planner_setup_seconds(const ob::Planner& planner) {
  const auto& properties = planner.getPlannerProgressProperties();
  const auto it = properties.find("setup time REAL");
  if (it == properties.end()) return 0.0;
  try {
    return std::stod(it->second());
  } catch (const std::exception&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

const std::vector<std::string>& planner_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& p : registry()) n.push_back(p.first);
    return n;
  }();
  return names;
}

PlannerVariant parse_planner_variant(const std::string& name) {
  PlannerVariant v;
  const auto colon = name.find(':');
  v.base = name.substr(0, colon);
  for (size_t at = colon; at != std::string::npos;) {
    const size_t next = name.find(':', at + 1);
    const std::string item =
        name.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ArgumentError("planner '" + name + "': expected BASE:NAME=VALUE[:NAME=VALUE...], got '" + item +
                          "'");
    v.params.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    at = next;
  }
  return v;
}

void require_known_planner(const std::string& variant) {
  const std::string name = parse_planner_variant(variant).base;
  const auto& names = planner_names();
  if (std::find(names.begin(), names.end(), name) != names.end()) return;
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw ArgumentError("unknown planner '" + name + "'; valid planners: " + list);
}

RunResult unsolved_result(const std::string& scene, const RunRequest& request) {
  RunResult r;
  r.scene = scene;
  r.planner = request.planner;
  r.seed = request.seed;
  r.iteration_limit = request.iterations;
  r.time_limit_s = request.time_limit_s;
  r.cpu_clock = request.cpu_clock;
  r.path_length = r.path_cost = r.reference_length = std::numeric_limits<double>::quiet_NaN();
  return r;
}

RunResult run_planner(const Scene& scene, const std::shared_ptr<const CollisionWorld>& world,
                      const RunRequest& request) {
  const PlannerVariant variant = parse_planner_variant(request.planner);
  const PlannerFactory& make_planner = factory(variant.base);
  std::vector<std::pair<std::string, std::string>> planner_params = variant.params;
  planner_params.insert(planner_params.end(), request.params.begin(), request.params.end());
  if (request.seed == 0) throw ArgumentError("seed must be >= 1 (OMPL replaces seed 0 by 1)");
  if ((request.iterations > 0) == (request.time_limit_s > 0.0))
    throw ArgumentError("give exactly one of an iteration count and a time limit");

  RunResult r = unsolved_result(scene.name, request);

  seed_ompl(request.seed);
  const ob::SpaceInformationPtr si = make_space_information(scene, world);
  const auto& space = *si->getStateSpace();
  const ob::ProblemDefinitionPtr pdef =
      make_problem_definition(si, scene.start, scene.goal, scene.goal_tolerance);
  // AM-RRT* installs a path-length objective in setup() (its sampler is its own). The potential
  // objective builds its Voronoi graph here; that time is put on the run's clock below, as AM-RRT*'s
  // own graph is built inside solve().
  double objective_wall_s = 0.0, objective_cpu_s = 0.0;
  // Tells request.on_run_clock that the run's clock runs while it lives (also when a planner throws).
  struct RunClockSpan {
    const std::function<void(bool)>& notify;
    explicit RunClockSpan(const std::function<void(bool)>& f) : notify(f) {
      if (notify) notify(true);
    }
    ~RunClockSpan() {
      if (notify) notify(false);
    }
    RunClockSpan(const RunClockSpan&) = delete;
    RunClockSpan& operator=(const RunClockSpan&) = delete;
  };
  if (uses_potential_objective(variant.base)) {
    const RunClockSpan on_clock(request.on_run_clock);
    const auto wall_start = std::chrono::steady_clock::now();
    const double cpu_start = process_cpu_seconds();
    pdef->setOptimizationObjective(std::make_shared<PotentialInformedObjective>(si, world));
    objective_wall_s = seconds_since(wall_start);
    objective_cpu_s = process_cpu_seconds() - cpu_start;
  } else if (variant.base.rfind("AMRRTstar", 0) != 0)
    pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

  ob::PlannerPtr planner;
  std::chrono::steady_clock::time_point solve_start_wall;
  double solve_start_cpu = 0.0;
  // Seconds since solve() began on the run's clock.
  const auto run_clock = [&] {
    return request.cpu_clock ? process_cpu_seconds() - solve_start_cpu : seconds_since(solve_start_wall);
  };
  pdef->setIntermediateSolutionCallback(
      [&r, &run_clock](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost cost) {
        if (r.improvements.empty() || cost.value() < r.improvements.back().cost)
          r.improvements.push_back({run_clock(), cost.value(), r.ptc_evaluations});
      });

  ob::PlannerStatus status = ob::PlannerStatus::UNKNOWN;
  try {
    planner = make_planner(si, world);
    for (const auto& [name, value] : planner_params) {
      if (!planner->params().hasParam(name)) {
        std::vector<std::string> names;
        planner->params().getParamNames(names);
        std::string list;
        for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
        throw ArgumentError("--param: " + request.planner + " has no parameter '" + name +
                            "'; it has: " + list);
      }
      if (!planner->params().setParam(name, value))
        throw ArgumentError("--param: " + request.planner + " rejected " + name + "=" + value);
    }
    planner->setProblemDefinition(pdef);
    const auto setup_start = std::chrono::steady_clock::now();
    planner->setup();
    r.setup_time_s = seconds_since(setup_start);
    std::map<std::string, std::string> params;
    {  // BIT*'s getters of retired parameters warn on every read.
      const auto level = ompl::msg::getLogLevel();
      ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
      planner->params().getParams(params);
      ompl::msg::setLogLevel(level);
    }
    r.settings.assign(params.begin(), params.end());

    // Either limit counts ptc evaluations, the quantity IterationTerminationCondition limits.
    ob::IterationTerminationCondition iteration_limit(request.iterations);
    const bool by_iterations = request.iterations > 0;
    const ob::PlannerTerminationCondition ptc([&] {
      ++r.ptc_evaluations;
      return by_iterations ? iteration_limit.eval() : run_clock() >= request.time_limit_s;
    });
    // The clock starts earlier by the objective's setup (0 unless it built a graph).
    solve_start_wall =
        std::chrono::steady_clock::now() - std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(objective_wall_s));
    {
      const RunClockSpan on_clock(request.on_run_clock);
      solve_start_cpu = process_cpu_seconds() - objective_cpu_s;
      status = planner->solve(ptc);
      r.time_s = seconds_since(solve_start_wall);
      r.cpu_time_s = process_cpu_seconds() - solve_start_cpu;
    }
    r.status = status.asString();
  } catch (const ArgumentError&) {
    throw;  // a bad --param is the caller's mistake, not a planner failure
  } catch (const std::exception& e) {
    r.status = "error";
    r.error = e.what();
  }
  if (!planner) return r;

  r.solved = static_cast<bool>(status) && r.error.empty();
  r.exact = r.solved && pdef->hasExactSolution();
  if (r.solved) {
    if (const auto path = std::dynamic_pointer_cast<og::PathGeometric>(pdef->getSolutionPath())) {
      for (const ob::State* state : path->getStates()) r.path.push_back(to_pose(space, state));
      r.path_length = planar_length(r.path);
      r.path_cost = path->cost(pdef->getOptimizationObjective()).value();
    }
  }
  // Planners that report no intermediate solutions (RRT) still found their final one: it is
  // recorded at the end of solve(), which is when it is known to have been reached at the latest.
  if (r.exact && std::isfinite(r.path_cost) &&
      (r.improvements.empty() || r.path_cost < r.improvements.back().cost))
    r.improvements.push_back({request.cpu_clock ? r.cpu_time_s : r.time_s, r.path_cost, r.ptc_evaluations});

  ob::PlannerData data(si);
  planner->getPlannerData(data);
  r.nodes = data.numVertices();
  if (request.collect_tree) r.tree = tree_segments(data);
  r.iterations = planner_iterations(*planner).value_or(r.ptc_evaluations);
  r.solve_setup_s =
      planner_setup_seconds(*planner) + (request.cpu_clock ? objective_cpu_s : objective_wall_s);
  return r;
}

}  // namespace amrrt::apps
