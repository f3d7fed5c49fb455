// The replanning loop of the README, as a vehicle stack would run it at 10 Hz (here with perfect
// tracking): prints each cycle's status and the ego state at the end.
#include <amrrt/pipeline/logging.hpp>
#include <amrrt/pipeline/replanner.hpp>
#include <amrrt/scene/scene_io.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE.yaml\n", argv[0]);
    return 2;
  }
  try {
    using namespace amrrt;
    set_log_level(LogLevel::Warning);
    const Scene scene = load_scene(argv[1]);
    ReplannerConfig config;
    config.planner = load_motion_planner_config(scene.source);
    Replanner replanner(config, scene);
    std::atomic<bool> stop{false};
    ReplanRequest request;
    request.ego = {scene.start.x, scene.start.y, scene.start.heading, 0, 0, 0, 0};
    request.cancel = &stop;
    int cycles = 0;
    for (; cycles < 50; ++cycles) {
      request.predictions = scene.dynamic_obstacles;
      request.deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(cycles ? 50 : 1000);
      const ReplanResult result = replanner.cycle(request);
      if (result.trajectory.empty()) {
        std::fprintf(stderr, "cycle %d: %s\n", cycles, result.message.c_str());
        return 1;
      }
      const TrajectoryPoint p = trajectory_point_at(result.trajectory, request.ego.t + 0.1);
      request.ego = {p.x, p.y, p.heading, p.curvature, p.v, p.a, p.t};
    }
    std::printf("%s: %d cycles, ego at x %.2f m, y %.2f m, v %.2f m/s after %.1f s\n", scene.name.c_str(),
                cycles, request.ego.x, request.ego.y, request.ego.v, request.ego.t);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
