#include "amrrt/path_optimization/obstacle_distance_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "amrrt/scene/grid_map.hpp"
#include "path_optimization/field_raster.hpp"
#include "scene/obstacle_changes.hpp"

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

// Nodes per side of the blocks the distance transform runs on (step 2 of the constructor).
constexpr int kBlockNodes = 4;

/// The one-dimensional squared Euclidean distance transform of Felzenszwalb and Huttenlocher
/// ("Distance transforms of sampled functions", 2012): d[q] = min_p (q - p)^2 + f[p], in O(n)
/// by the lower envelope of the parabolas rooted at each p. `v` and `z` are scratch (n, n + 1).
void distance_transform_1d(const double* f, int n, double* d, std::vector<int>& v, std::vector<double>& z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Where the parabola rooted at q starts to lie below the one rooted at p.
  const auto meet = [f](int p, int q) {
    return ((f[q] + static_cast<double>(q) * q) - (f[p] + static_cast<double>(p) * p)) / (2.0 * (q - p));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s = meet(v[k], q);
    while (s <= z[k]) s = meet(v[--k], q);
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

/// v.assign(n, value), polled as it goes: the first touch of a map-sized array (page faults) takes
/// a large share of a build (0.4 s CPU for 134 MB on the 4096^2 checkerboard).
template <class T>
void assign_polled(std::vector<T>& v, std::size_t n, T value, detail::Poller& poll) {
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  v.clear();
  v.reserve(n);
  while (v.size() < n) {
    const std::size_t k = std::min(kChunk, n - v.size());
    v.insert(v.end(), k, value);
    poll.add(k);
  }
}

/// The exact squared transform of the boundary blocks (rows then columns): each block's squared
/// distance, in blocks, to the nearest block flagged boundary (kFar without one).
void block_transform(const std::vector<char>& boundary, int bx, int by, std::vector<double>& blocks,
                     detail::Poller* poll = nullptr) {
  blocks.resize(boundary.size());
  for (size_t k = 0; k < boundary.size(); ++k) blocks[k] = boundary[k] ? 0.0 : detail::kFar;
  const int n = std::max(bx, by);
  std::vector<double> f(static_cast<size_t>(n)), out(static_cast<size_t>(n)), z(static_cast<size_t>(n) + 1);
  std::vector<int> v(static_cast<size_t>(n));
  for (int j = 0; j < by; ++j) {
    double* row = &blocks[static_cast<size_t>(j) * bx];
    std::copy(row, row + bx, f.begin());
    distance_transform_1d(f.data(), bx, row, v, z);
    if (poll) poll->add(static_cast<std::size_t>(bx));
  }
  for (int i = 0; i < bx; ++i) {
    for (int j = 0; j < by; ++j) f[static_cast<size_t>(j)] = blocks[static_cast<size_t>(j) * bx + i];
    distance_transform_1d(f.data(), by, out.data(), v, z);
    for (int j = 0; j < by; ++j) blocks[static_cast<size_t>(j) * bx + i] = out[static_cast<size_t>(j)];
    if (poll) poll->add(static_cast<std::size_t>(by));
  }
}

/// Least signed distance from p to the grid layer's cells, exact when it is at most `reach` (otherwise
/// some larger value, or infinity). The cells are searched in rings of growing Chebyshev distance k
/// about p's cell (clamped to the grid); every cell of ring k is at least (k - 1) resolutions from p,
/// so the search ends once that exceeds the least distance so far or `reach`.
double grid_nearest(const OccupancyGrid& grid, const Vec2& p, double reach) {
  double best = std::numeric_limits<double>::infinity();
  const double r = grid.resolution;
  const auto cell = [&](double v, double o, int count) {
    return static_cast<int>(std::clamp(std::floor((v - o) / r), 0.0, static_cast<double>(count - 1)));
  };
  const int cx = cell(p.x(), grid.origin.x(), grid.width), cy = cell(p.y(), grid.origin.y(), grid.height);
  const auto take = [&](int x, int y) {
    if (!grid.is_occupied(x, y)) return;
    const Vec2 q = (p - grid.origin - r * Vec2(x + 0.5, y + 0.5)).cwiseAbs() - Vec2::Constant(0.5 * r);
    best = std::min(best, q.cwiseMax(Vec2::Zero()).norm() + std::min(std::max(q.x(), q.y()), 0.0));
  };
  const int rings = std::max({cx, cy, grid.width - 1 - cx, grid.height - 1 - cy});
  for (int k = 0; k <= rings; ++k) {
    if (k > 0 && (k - 1) * r > std::min(best, reach)) break;
    const int x0 = std::max(0, cx - k), x1 = std::min(grid.width - 1, cx + k);
    for (const int y : {cy - k, cy + k}) {  // the ring's top and bottom rows
      if (y < 0 || y >= grid.height || (k == 0 && y != cy)) continue;
      for (int x = x0; x <= x1; ++x) take(x, y);
      if (k == 0) break;
    }
    for (int y = std::max(0, cy - k + 1); y <= std::min(grid.height - 1, cy + k - 1); ++y) {  // its sides
      if (cx - k >= 0) take(cx - k, y);
      if (cx + k < grid.width) take(cx + k, y);
    }
  }
  return best;
}

}  // namespace

/// Step 3 of the constructor for one node (see there): its value from what steps 1 and 2 found.
struct ObstacleDistanceField::NodeValue {
  Vec2 origin;
  double h, band;
  Bounds2 bounds;
  int bx;
  const std::vector<double>& blocks;
  const OccupancyGrid* grid;
  // Every obstacle boundary point lies in a boundary block, within half a block diagonal
  // H / sqrt(2) of its centre (H = kBlockNodes h), and every boundary block holds one; a node lies
  // within (kBlockNodes - 1) h / sqrt(2) of its own block's centre. So the block distance D (times H)
  // is within kBlockError = (2 kBlockNodes - 1) h / sqrt(2) of the node's distance to the nearest
  // boundary.
  double block_error = (2 * kBlockNodes - 1) * h / std::sqrt(2.0);
  double block_size = kBlockNodes * h;
  double beyond_band = std::nextafter(band, std::numeric_limits<double>::infinity());

  // The block distance D in metres (infinity without a boundary block).
  double block_metres(double block) const {
    return block >= detail::kFar ? std::numeric_limits<double>::infinity() : std::sqrt(block) * block_size;
  }

  // The value of node (i, j) whose least splatted distance is `nearest`; `exact` says whether it was
  // sampled exactly.
  double operator()(int i, int j, double nearest, bool inside, bool& exact) const {
    const Vec2 p = origin + h * Vec2(i, j);
    const double walls = std::min(
        {p.x() - bounds.min.x(), p.y() - bounds.min.y(), bounds.max.x() - p.x(), bounds.max.y() - p.y()});
    return (*this)(p, walls,
                   block_metres(blocks[static_cast<size_t>(j / kBlockNodes) * bx + i / kBlockNodes]), nearest,
                   inside, exact);
  }

  // The same at node position p, with its wall distance and block distance D (metres) given.
  double operator()(const Vec2& p, double walls, double boundary, double nearest, bool inside,
                    bool& exact) const {
    const bool near = boundary - block_error <= band;
    double value = std::min(walls, nearest);
    if (grid && near) value = std::min(value, grid_nearest(*grid, p, boundary + block_error));
    exact = value <= band || std::abs(walls) <= band;
    if (exact) return value;
    // Beyond the band (the exact value is), so is the value: the bound still holds. Outside
    // the obstacles the least distance found is an upper bound of the clearance, so the
    // smaller of it and D is as close as D (and exact where a distance that near was found).
    const double estimate = inside ? boundary : std::min(boundary, value);
    const double far = std::max(estimate, beyond_band);
    return std::min(walls, inside ? -far : far);
  }
};

ObstacleDistanceField::ObstacleDistanceField(const CollisionWorld& world, double resolution_m, double band_m,
                                             bool updatable, const StopCondition& stop)
    : resolution_(resolution_m), band_(band_m), bounds_(world.bounds()), updatable_(updatable) {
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
  const size_t nodes = static_cast<size_t>(nx_) * ny_;
  detail::Poller poll(&stop);
  if (stop.should_stop()) throw Stopped();

  // 1. Rasterize the obstacles: boundary squares and inside nodes, in time linear in their area.
  detail::Raster raster;
  raster.nx = nx_;
  raster.ny = ny_;
  raster.origin = origin_;
  raster.h = resolution_m;
  assign_polled(raster.boundary, nodes, char{0}, poll);
  assign_polled(raster.inside, nodes, char{0}, poll);
  raster.poll = &poll;
  for (const StaticObstacle& obstacle : world.obstacles()) detail::rasterize(raster, obstacle.shape);
  if (world.occupancy()) raster.add_grid(*world.occupancy());
  raster.poll = nullptr;
  // Boundaries beyond the grid are not rasterized: inside an obstacle reaching past the grid's
  // outer ring the ring stands in for them (the depth is then capped at the distance to the ring).
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; i += (j == 0 || j == ny_ - 1 || i == nx_ - 1) ? 1 : nx_ - 1)
      if (raster.inside[raster.index(i, j)]) raster.boundary[raster.index(i, j)] = 1;

  // 2. Distance to the nearest boundary square, on blocks of kBlockNodes x kBlockNodes nodes: a block
  // is boundary when one of its squares is, and the exact squared transform of the boundary blocks
  // (rows then columns) gives each block's distance, in blocks, to the nearest boundary block. Only
  // nodes beyond the band take it (the band's values are exact), so a transform of every node would
  // buy precision nobody reads at kBlockNodes^2 times the cost.
  bx_ = (nx_ + kBlockNodes - 1) / kBlockNodes;
  by_ = (ny_ + kBlockNodes - 1) / kBlockNodes;
  std::vector<char> block_boundary(static_cast<size_t>(bx_) * by_, 0);
  for (int j = 0; j < ny_; ++j) {
    const char* row = &raster.boundary[raster.index(0, j)];
    char* flags = &block_boundary[static_cast<size_t>(j / kBlockNodes) * bx_];
    static_assert(kBlockNodes == sizeof(std::uint32_t), "a block's row is read as one word");
    int c = 0;
    for (; (c + 1) * kBlockNodes <= nx_; ++c) {  // the whole blocks' rows, a word each
      std::uint32_t word;
      std::memcpy(&word, row + c * kBlockNodes, sizeof word);
      flags[c] |= word != 0;
    }
    for (int i = c * kBlockNodes; i < nx_; ++i) flags[c] |= row[i];
  }
  std::vector<double> blocks;
  block_transform(block_boundary, bx_, by_, blocks, &poll);

  // 3. Nodes within the band get exact values: for circles and boxes by splatting each one's
  // closed-form signed distance over the nodes of its bounding box grown by the band (any obstacle
  // nearer than the band is then among those taken), for grid layer cells by the cells within
  // D + kBlockError of the node (the nearest one is among them), and for polygons by splatting each
  // edge's distance over its nodes within the band (signed by the polygon's own raster). A value so
  // found within the band is exact (every obstacle that near was taken). The rest take +-D (the
  // sign from the inside raster), kept beyond the band, or the exact wall distance when smaller.
  // The least signed distance found so far per node: in values_ itself unless it is kept for updates.
  std::vector<double>& nearest = updatable ? nearest_ : values_;
  assign_polled(nearest, nodes, std::numeric_limits<double>::infinity(), poll);
  for (const StaticObstacle& obstacle : world.obstacles())
    detail::splat_shape(obstacle.shape, band_m, origin_, resolution_m, nx_, ny_, nearest,
                        detail::NodeWindow{}, &poll);
  if (updatable) {
    assign_polled(values_, nodes, 0.0, poll);
    assign_polled(exact_, nodes, char{0}, poll);
  }
  const NodeValue value{origin_, resolution_m, band_m, b, bx_, blocks, world.occupancy().get()};
  std::vector<double> block_row(static_cast<size_t>(bx_));  // D in metres along the row's blocks
  for (int j = 0; j < ny_; ++j) {
    poll.add(static_cast<std::size_t>(nx_));
    if (j % kBlockNodes == 0)
      for (int c = 0; c < bx_; ++c)
        block_row[static_cast<size_t>(c)] =
            value.block_metres(blocks[static_cast<size_t>(j / kBlockNodes) * bx_ + c]);
    const double y = origin_.y() + resolution_m * j;
    const double walls_y = std::min(y - b.min.y(), b.max.y() - y);
    for (int i = 0; i < nx_; ++i) {
      const size_t k = static_cast<size_t>(j) * nx_ + i;
      const double x = origin_.x() + resolution_m * i;
      const double walls = std::min({x - b.min.x(), walls_y, b.max.x() - x});
      bool exact = false;
      values_[k] = value(Vec2(x, y), walls, block_row[static_cast<size_t>(i / kBlockNodes)], nearest[k],
                         raster.inside[k], exact);
      exact_nodes_ += exact;
      if (updatable) exact_[k] = exact;
    }
  }
  updated_nodes_ = nodes;
  if (updatable) {
    boundary_ = std::move(raster.boundary);
    inside_ = std::move(raster.inside);
    block_boundary_ = std::move(block_boundary);
    blocks_ = std::move(blocks);
  }
}

void ObstacleDistanceField::update(const CollisionWorld& from, const CollisionWorld& to) {
  const auto rebuild = [&] { *this = ObstacleDistanceField(to, resolution_, band_, true); };
  const Bounds2& b = to.bounds();
  if (!updatable_ || !std::isfinite(band_) || b.min != bounds_.min || b.max != bounds_.max ||
      from.occupancy() != to.occupancy())
    return rebuild();
  const detail::ObstacleChanges changes = detail::obstacle_changes(from.obstacles(), to.obstacles());
  std::vector<std::pair<Vec2, Vec2>> boxes;
  for (const std::size_t k : changes.removed) boxes.push_back(detail::shape_box(from.obstacles()[k].shape));
  for (const std::size_t k : changes.added) boxes.push_back(detail::shape_box(to.obstacles()[k].shape));
  updated_nodes_ = 0;
  if (boxes.empty()) return;
  const double h = resolution_;
  const auto window = [&](const Vec2& lo, const Vec2& hi) {
    const auto [i0, i1] = detail::node_range(lo.x(), hi.x(), origin_.x(), h, nx_);
    const auto [j0, j1] = detail::node_range(lo.y(), hi.y(), origin_.y(), h, ny_);
    return detail::NodeWindow{i0, j0, i1, j1};
  };
  const auto area = [](const detail::NodeWindow& w) {
    return w.i1 < w.i0 || w.j1 < w.j0 ? 0.0 : double(w.i1 - w.i0 + 1) * double(w.j1 - w.j0 + 1);
  };
  // The nodes whose raster (the squares a changed obstacle meets, the nodes inside it) and whose
  // splatted distances (within the band of one) may change: their boxes grown by a cell, and by the
  // band and a cell.
  std::vector<detail::NodeWindow> raster_windows, splat_windows;
  double covered = 0.0;
  for (const auto& [lo, hi] : boxes) {
    const Vec2 cell = Vec2::Constant(h), reach = Vec2::Constant(band_ + h);
    raster_windows.push_back(window(lo - cell, hi + cell));
    splat_windows.push_back(window(lo - reach, hi + reach));
    covered += area(splat_windows.back());
  }
  // Past half the nodes a build is as cheap.
  if (covered > 0.5 * static_cast<double>(values_.size())) return rebuild();
  const auto metres = [&](const detail::NodeWindow& w, double grow) {
    return Bounds2{origin_ + h * Vec2(w.i0, w.j0) - Vec2::Constant(grow),
                   origin_ + h * Vec2(w.i1, w.j1) + Vec2::Constant(grow)};
  };

  // 1. The raster in the windows, from every obstacle meeting them (writes outside a window repeat
  // what an unchanged obstacle already wrote there).
  detail::Raster raster;
  raster.nx = nx_;
  raster.ny = ny_;
  raster.origin = origin_;
  raster.h = h;
  raster.boundary = std::move(boundary_);
  raster.inside = std::move(inside_);
  std::vector<char> taken(to.obstacles().size(), 0);
  for (const detail::NodeWindow& w : raster_windows)
    for (int j = w.j0; j <= w.j1; ++j)
      for (int i = w.i0; i <= w.i1; ++i)
        raster.boundary[raster.index(i, j)] = raster.inside[raster.index(i, j)] = 0;
  for (const detail::NodeWindow& w : raster_windows) {
    if (area(w) == 0.0) continue;
    const Bounds2 reach = metres(w, h);
    for (const std::size_t k : to.obstacles_meeting(reach))
      if (!taken[k]) {
        taken[k] = 1;
        detail::rasterize(raster, to.obstacles()[k].shape);
      }
    if (to.occupancy()) raster.add_grid(*to.occupancy(), reach.min, reach.max);
    for (int j = w.j0; j <= w.j1; ++j)
      for (int i = w.i0; i <= w.i1; ++i)
        if ((i == 0 || j == 0 || i == nx_ - 1 || j == ny_ - 1) && raster.inside[raster.index(i, j)])
          raster.boundary[raster.index(i, j)] = 1;
  }
  // 2. The boundary blocks the windows meet, and the block transform again (a pass over the blocks).
  for (const detail::NodeWindow& w : raster_windows)
    for (int bj = w.j0 / kBlockNodes; w.j1 >= w.j0 && bj <= w.j1 / kBlockNodes; ++bj)
      for (int bi = w.i0 / kBlockNodes; w.i1 >= w.i0 && bi <= w.i1 / kBlockNodes; ++bi) {
        char flag = 0;
        for (int j = bj * kBlockNodes; j < std::min(ny_, (bj + 1) * kBlockNodes) && !flag; ++j)
          for (int i = bi * kBlockNodes; i < std::min(nx_, (bi + 1) * kBlockNodes); ++i)
            flag |= raster.boundary[raster.index(i, j)];
        block_boundary_[static_cast<size_t>(bj) * bx_ + bi] = flag;
      }
  std::vector<double> blocks;
  block_transform(block_boundary_, bx_, by_, blocks);
  // 3. The splatted distances in the windows, from every obstacle within the band of them.
  for (const detail::NodeWindow& w : splat_windows)
    for (int j = w.j0; j <= w.j1; ++j)
      std::fill(nearest_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(j) * nx_ + w.i0),
                nearest_.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(j) * nx_ + w.i1 + 1),
                std::numeric_limits<double>::infinity());
  for (const detail::NodeWindow& w : splat_windows) {
    if (area(w) == 0.0) continue;
    for (const std::size_t k : to.obstacles_meeting(metres(w, band_ + h)))
      detail::splat_shape(to.obstacles()[k].shape, band_, origin_, h, nx_, ny_, nearest_, w);
  }
  // 4. The values of the nodes in the windows and in the blocks whose distance changed.
  const NodeValue value{origin_, h, band_, bounds_, bx_, blocks, to.occupancy().get()};
  const auto recompute = [&](int i, int j) {
    const size_t k = static_cast<size_t>(j) * nx_ + i;
    bool exact = false;
    values_[k] = value(i, j, nearest_[k], raster.inside[k], exact);
    exact_nodes_ = exact_nodes_ - exact_[k] + exact;
    exact_[k] = exact;
    ++updated_nodes_;
  };
  for (const std::vector<detail::NodeWindow>* windows : {&raster_windows, &splat_windows})
    for (const detail::NodeWindow& w : *windows)
      for (int j = w.j0; j <= w.j1; ++j)
        for (int i = w.i0; i <= w.i1; ++i) recompute(i, j);
  for (int bj = 0; bj < by_; ++bj)
    for (int bi = 0; bi < bx_; ++bi) {
      const size_t c = static_cast<size_t>(bj) * bx_ + bi;
      if (blocks[c] == blocks_[c]) continue;
      for (int j = bj * kBlockNodes; j < std::min(ny_, (bj + 1) * kBlockNodes); ++j)
        for (int i = bi * kBlockNodes; i < std::min(nx_, (bi + 1) * kBlockNodes); ++i) recompute(i, j);
    }
  blocks_ = std::move(blocks);
  boundary_ = std::move(raster.boundary);
  inside_ = std::move(raster.inside);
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
