#include "amrrt/path_optimization/obstacle_distance_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace amrrt {
namespace {

// Catmull-Rom weights of the four nodes around a cell (at -1, 0, 1, 2) for local t in [0, 1].
std::array<double, 4> catmull_rom(double t) {
  const double t2 = t * t, t3 = t2 * t;
  return {0.5 * (-t3 + 2.0 * t2 - t), 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0), 0.5 * (-3.0 * t3 + 4.0 * t2 + t),
          0.5 * (t3 - t2)};
}
std::array<double, 4> catmull_rom_derivative(double t) {
  const double t2 = t * t;
  return {0.5 * (-3.0 * t2 + 4.0 * t - 1.0), 0.5 * (9.0 * t2 - 10.0 * t), 0.5 * (-9.0 * t2 + 8.0 * t + 1.0),
          0.5 * (3.0 * t2 - 2.0 * t)};
}

constexpr int kBlock = 8;  // nodes per coarse block edge

}  // namespace

ObstacleDistanceField::ObstacleDistanceField(const CollisionWorld& world, double resolution_m, double band_m)
    : resolution_(resolution_m) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    throw std::invalid_argument("ObstacleDistanceField: resolution must be positive and finite");
  if (!(band_m > 0.0)) throw std::invalid_argument("ObstacleDistanceField: band must be positive");
  constexpr int kPadding = 2;
  const Bounds2& b = world.bounds();
  const double cells_x = std::ceil(b.width() / resolution_m), cells_y = std::ceil(b.height() / resolution_m);
  if ((cells_x + 2 * kPadding + 1) * (cells_y + 2 * kPadding + 1) > 4e7)
    throw std::invalid_argument("ObstacleDistanceField: resolution too fine for the bounds (over 4e7 nodes)");
  nx_ = static_cast<int>(cells_x) + 2 * kPadding + 1;
  ny_ = static_cast<int>(cells_y) + 2 * kPadding + 1;
  origin_ = b.min - Vec2::Constant(kPadding * resolution_m);
  values_.assign(static_cast<size_t>(nx_) * ny_, 0.0);
  auto exact = [&](int ix, int iy) {
    ++exact_nodes_;
    return world.point_clearance(origin_ + resolution_m * Vec2(ix, iy));
  };
  // Coarse corners every kBlock nodes (the last block may be shorter).
  const int bx = (nx_ - 1 + kBlock - 1) / kBlock, by = (ny_ - 1 + kBlock - 1) / kBlock;
  auto corner_index = [&](int k, int n) { return std::min(k * kBlock, n - 1); };
  std::vector<double> corners(static_cast<size_t>(bx + 1) * (by + 1));
  for (int j = 0; j <= by; ++j)
    for (int i = 0; i <= bx; ++i)
      corners[static_cast<size_t>(j) * (bx + 1) + i] = exact(corner_index(i, nx_), corner_index(j, ny_));
  // Nodes of blocks near the boundary first (exactly), then those only in far blocks.
  std::vector<char> done(values_.size(), 0);
  for (int pass = 0; pass < 2; ++pass)
    for (int j = 0; j < by; ++j)
      for (int i = 0; i < bx; ++i) {
        const int x0 = corner_index(i, nx_), x1 = corner_index(i + 1, nx_);
        const int y0 = corner_index(j, ny_), y1 = corner_index(j + 1, ny_);
        const double c00 = corners[static_cast<size_t>(j) * (bx + 1) + i],
                     c10 = corners[static_cast<size_t>(j) * (bx + 1) + i + 1],
                     c01 = corners[static_cast<size_t>(j + 1) * (bx + 1) + i],
                     c11 = corners[static_cast<size_t>(j + 1) * (bx + 1) + i + 1];
        // Every point of the block is within half its diagonal of a corner.
        const double reach = 0.5 * resolution_m * std::hypot(x1 - x0, y1 - y0);
        const bool far = std::min({c00, c10, c01, c11}) - reach > band_m ||
                         std::max({c00, c10, c01, c11}) + reach < -band_m;
        if (far != (pass == 1)) continue;
        for (int iy = y0; iy <= y1; ++iy)
          for (int ix = x0; ix <= x1; ++ix) {
            const size_t index = static_cast<size_t>(iy) * nx_ + ix;
            if (done[index]) continue;
            done[index] = 1;
            const bool corner = (ix == x0 || ix == x1) && (iy == y0 || iy == y1);
            if (corner) {
              values_[index] = ix == x0 ? (iy == y0 ? c00 : c01) : (iy == y0 ? c10 : c11);
            } else if (far) {
              const double tx = static_cast<double>(ix - x0) / (x1 - x0),
                           ty = static_cast<double>(iy - y0) / (y1 - y0);
              values_[index] = (1 - ty) * ((1 - tx) * c00 + tx * c10) + ty * ((1 - tx) * c01 + tx * c11);
            } else {
              values_[index] = exact(ix, iy);
            }
          }
      }
}

double ObstacleDistanceField::distance(const Vec2& p, Vec2* gradient) const {
  // Cells whose four-node stencil lies inside the grid: local coordinates [1, n - 2].
  const Vec2 local = (p - origin_) / resolution_;
  const Vec2 clamped(std::clamp(local.x(), 1.0, nx_ - 2.0), std::clamp(local.y(), 1.0, ny_ - 2.0));
  const int cx = std::min(static_cast<int>(clamped.x()), nx_ - 3);
  const int cy = std::min(static_cast<int>(clamped.y()), ny_ - 3);
  const double tx = clamped.x() - cx, ty = clamped.y() - cy;
  const auto wx = catmull_rom(tx), wy = catmull_rom(ty);
  double value = 0.0;
  Vec2 grad = Vec2::Zero();
  if (gradient) {
    const auto dwx = catmull_rom_derivative(tx), dwy = catmull_rom_derivative(ty);
    for (int j = 0; j < 4; ++j) {
      const double* row = &values_[static_cast<size_t>(cy - 1 + j) * nx_ + (cx - 1)];
      const double along = wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3];
      const double slope = dwx[0] * row[0] + dwx[1] * row[1] + dwx[2] * row[2] + dwx[3] * row[3];
      value += wy[j] * along;
      grad.x() += wy[j] * slope;
      grad.y() += dwy[j] * along;
    }
    grad /= resolution_;
  } else {
    for (int j = 0; j < 4; ++j) {
      const double* row = &values_[static_cast<size_t>(cy - 1 + j) * nx_ + (cx - 1)];
      value += wy[j] * (wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3]);
    }
  }
  // Beyond the grid: the value at the nearest grid point minus the distance to it.
  const Vec2 outside = (local - clamped) * resolution_;
  const double beyond = outside.norm();
  if (beyond > 0.0) {
    value -= beyond;
    if (gradient) {
      if (local.x() != clamped.x()) grad.x() = 0.0;
      if (local.y() != clamped.y()) grad.y() = 0.0;
      grad -= outside / beyond;
    }
  }
  if (gradient) *gradient = grad;
  return value;
}

}  // namespace amrrt
