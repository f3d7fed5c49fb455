#include "amrrt/pipeline/predicted_occupancy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "support/checked_int.hpp"

namespace amrrt {

std::vector<StaticObstacle> predicted_occupancy(const std::vector<DynamicObstacle>& predictions, double t,
                                                const OccupancyOptions& options) {
  if (!(std::isfinite(options.horizon) && options.horizon > 0.0 && std::isfinite(options.step) &&
        options.step > 0.0 && options.horizon / options.step <= 1e4))
    throw std::invalid_argument("OccupancyOptions: horizon and step must be > 0, horizon / step <= 1e4");
  if (!(options.max_speed >= 0.0 && std::isfinite(options.inflation) && options.inflation >= 0.0))
    throw std::invalid_argument("OccupancyOptions: max_speed and inflation must be >= 0");
  std::vector<StaticObstacle> occupancy;
  const double first = std::floor(t / options.step) * options.step;
  // A count independent of t, so that a standing obstacle gives the same shapes all the time.
  const int samples =
      detail::checked_int(std::ceil(options.horizon / options.step), "predicted_occupancy: samples") + 2;
  const double d = options.inflation;
  for (const DynamicObstacle& obstacle : predictions) {
    const double last = first + samples * options.step;
    const Vec2 travel =
        obstacle.trajectory.pose_at(last).position() - obstacle.trajectory.pose_at(first).position();
    if (travel.norm() > options.max_speed * (last - first)) continue;
    for (int k = 0; k <= samples; ++k) {
      const double time = first + k * options.step;
      const Pose2 pose = obstacle.trajectory.pose_at(time);
      const Footprint& f = obstacle.footprint;
      Shape shape = f.is_disk() ? Shape(Circle{pose.position(), f.radius + d})
                                : Shape(OrientedBox{pose.to_world(f.center_offset), f.length + 2.0 * d,
                                                    f.width + 2.0 * d, pose.heading});
      occupancy.push_back(StaticObstacle{std::move(shape), obstacle.name + "@" + std::to_string(time)});
    }
  }
  return occupancy;
}

}  // namespace amrrt
