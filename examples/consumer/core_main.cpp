// A vehicle stack's use of the planner alone (amrrt::amrrt, no file formats): the scene is built in
// code — a 40 x 10 m yard with two parked cars and a bollard — and a 4.5 x 1.8 m car plans through it.
#include <amrrt/pipeline/motion_planner.hpp>
#include <cstdio>
#include <exception>

int main() {
  try {
    amrrt::Scene scene;
    scene.name = "yard";
    scene.bounds = amrrt::Bounds2{amrrt::Vec2(0.0, 0.0), amrrt::Vec2(40.0, 10.0)};
    scene.robot = amrrt::Footprint::rectangle(4.5, 1.8, amrrt::Vec2(1.35, 0.0));
    scene.start = amrrt::Pose2{3.0, 2.5, 0.0};
    scene.goal = amrrt::Pose2{34.0, 7.5, 0.0};
    scene.goal_tolerance = 1.0;
    scene.obstacles.push_back({amrrt::OrientedBox{amrrt::Vec2(17.0, 2.5), 4.5, 1.8, 0.0}, "parked"});
    scene.obstacles.push_back({amrrt::OrientedBox{amrrt::Vec2(27.0, 7.5), 4.5, 1.8, 0.0}, "parked"});
    scene.obstacles.push_back({amrrt::Circle{amrrt::Vec2(5.0, 9.3), 0.3}, "bollard"});
    amrrt::MotionPlanner planner;
    const amrrt::MotionPlan plan = planner.plan(scene);
    if (!plan.message.empty()) std::printf("%s\n", plan.message.c_str());
    std::printf("%s: %s, %zu trajectory points, max curvature %.3f of %.3f 1/m, %.1f ms\n",
                scene.name.c_str(), amrrt::to_string(plan.status).c_str(), plan.trajectory.size(),
                plan.max_curvature, plan.curvature_limit.value_or(0.0), plan.total_time.wall_ms);
    return plan.status == amrrt::MotionPlanStatus::Ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
