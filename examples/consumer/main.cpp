// The smallest use of the installed amrrt package: plan a scene with the whole pipeline
// (AM-RRT*, B-spline optimization, s-t speed planning) and print the timed trajectory.
#include <amrrt/pipeline/motion_planner.hpp>
#include <amrrt/scene/scene_io.hpp>
#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE.yaml\n", argv[0]);
    return 2;
  }
  try {
    const amrrt::Scene scene = amrrt::load_scene(argv[1]);
    amrrt::MotionPlanner planner(amrrt::load_motion_planner_config(argv[1]));
    const amrrt::MotionPlan plan = planner.plan(scene);
    std::printf("%s: %s, path %.3f m, %zu trajectory points, %.1f ms\n", scene.name.c_str(),
                amrrt::to_string(plan.status).c_str(), plan.optimized_path_length, plan.trajectory.size(),
                plan.total_time.wall_ms);
    std::printf("%8s %8s %8s %9s %9s %7s %7s\n", "t[s]", "x[m]", "y[m]", "head[rad]", "kappa[1/m]", "v[m/s]",
                "a[m/s2]");
    for (const amrrt::TrajectoryPoint& p : plan.trajectory)
      std::printf("%8.2f %8.3f %8.3f %9.3f %9.3f %7.3f %7.3f\n", p.t, p.x, p.y, p.heading, p.curvature, p.v,
                  p.a);
    return plan.status == amrrt::MotionPlanStatus::Ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
