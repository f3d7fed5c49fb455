#include "amrrt/speed_planning/dp_speed.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amrrt/speed_planning/speed_envelope.hpp"
#include "support/checked_int.hpp"

namespace amrrt {

DpSpeedResult plan_speed_dp(const StObstacleSpace& space, const SpeedState& start,
                            const DpSpeedConfig& config) {
  validate(config.limits, config.cost);
  if (!(config.time_step > 0.0)) throw std::invalid_argument("DpSpeedConfig: time_step must be > 0");
  if (!(config.s_step > 0.0)) throw std::invalid_argument("DpSpeedConfig: s_step must be > 0");
  validate_speed_start(space, start, config.limits, "plan_speed_dp");

  const SpeedLimits& limits = config.limits;
  const ReferenceLine& path = space.path();
  const double t_end = space.t_end();
  const double stop_by = path.length();
  const SpeedEnvelope envelope(path, limits);
  const int columns =
      detail::checked_int(std::ceil((t_end - start.t) / config.time_step - 1e-9), "dp_speed: columns");
  const int rows =
      detail::checked_int(std::floor((std::min(space.s_end(), stop_by) - start.s) / config.s_step + 1e-9),
                          "dp_speed: rows") +
      1;
  auto column_time = [&](int i) { return i == columns ? t_end : start.t + i * config.time_step; };

  struct Cell {
    double cost = std::numeric_limits<double>::infinity();
    double v = 0.0, a = 0.0;
    int parent_row = -1;
    SpeedEdge edge;
  };
  std::vector<std::vector<Cell>> grid(static_cast<size_t>(columns) + 1,
                                      std::vector<Cell>(static_cast<size_t>(rows)));
  DpSpeedResult result;
  if (space.is_free(start.s, start.t)) grid[0][0] = {0.0, start.v, start.a, -1, {}};

  for (int i = 0; i < columns; ++i) {
    const double t = column_time(i), tau = column_time(i + 1) - t;
    for (int j = 0; j < rows; ++j) {
      const Cell& cell = grid[static_cast<size_t>(i)][static_cast<size_t>(j)];
      if (!std::isfinite(cell.cost)) continue;
      const SpeedState from{t, start.s + j * config.s_step, cell.v, cell.a};
      // Rows reachable within the limits: from braking (to rest, if it comes to that) to
      // accelerating as far as a_max and v_max allow.
      const double ds_lo = from.v + limits.a_min * tau >= 0.0 ? from.v * tau + 0.5 * limits.a_min * tau * tau
                                                              : from.v * from.v / (-2.0 * limits.a_min);
      const double a_hi = std::min(limits.a_max, (limits.v_max - from.v) / tau);
      const double ds_hi = from.v * tau + 0.5 * a_hi * tau * tau;
      const int lo =
          j + std::max(0, detail::checked_int(std::ceil(ds_lo / config.s_step - 1e-9), "dp_speed: lo"));
      const int hi = std::min(
          rows - 1, j + detail::checked_int(std::floor(ds_hi / config.s_step + 1e-9), "dp_speed: hi"));
      for (int k = lo; k <= hi; ++k) {
        ++result.edges_evaluated;
        auto edge = connect_speed_states(from, t + tau, start.s + k * config.s_step, envelope);
        if (!edge) continue;
        double cost = cell.cost, previous_a = cell.a;
        for (const SpeedPiece& p : edge->pieces) {
          cost += piece_cost(p, previous_a, config.cost, space);
          previous_a = p.a;
        }
        Cell& next = grid[static_cast<size_t>(i) + 1][static_cast<size_t>(k)];
        if (cost >= next.cost || !edge_is_free(*edge, space)) continue;
        next = {cost, std::max(0.0, edge->end_v()), edge->end_a(), j, std::move(*edge)};
      }
    }
  }

  int best = -1;
  const auto& last = grid[static_cast<size_t>(columns)];
  for (int j = 0; j < rows; ++j) {
    const Cell& cell = last[static_cast<size_t>(j)];
    if (!std::isfinite(cell.cost) || (best >= 0 && cell.cost >= last[static_cast<size_t>(best)].cost))
      continue;
    if (can_stop_safely({t_end, start.s + j * config.s_step, cell.v, cell.a}, limits, space)) best = j;
  }
  if (best < 0) {
    result.profile = braking_profile(start, t_end, limits, space);
    return result;
  }
  std::vector<SpeedPiece> pieces;
  for (int i = columns, j = best; i > 0; --i) {
    const Cell& cell = grid[static_cast<size_t>(i)][static_cast<size_t>(j)];
    pieces.insert(pieces.begin(), cell.edge.pieces.begin(), cell.edge.pieces.end());
    j = cell.parent_row;
  }
  result.profile.status = SpeedStatus::Ok;
  result.profile.pieces = std::move(pieces);
  result.profile.samples = sample_pieces(result.profile.pieces, path);
  result.profile.cost = last[static_cast<size_t>(best)].cost;
  result.profile.first_conflict_time = std::numeric_limits<double>::quiet_NaN();
  return result;
}

}  // namespace amrrt
