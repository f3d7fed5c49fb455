// Loads a scene through the installed amrrt package and checks its start and goal.
#include <amrrt/scene/collision_world.hpp>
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
    const amrrt::CollisionWorld world(scene);
    std::printf("%s: %zu obstacles, start clearance %.3f m, goal clearance %.3f m\n", scene.name.c_str(),
                scene.obstacles.size(), world.clearance(scene.start), world.clearance(scene.goal));
    return world.is_valid(scene.start) && world.is_valid(scene.goal) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
