#pragma once
// The lattice of plan_guided_dubins_path (internal to guided_dubins_path.cpp, and its test): stations of
// candidate poses along the guide, forward Dubins edges between them, and the shortest route by the
// stations' order, solved once and repaired after each rejected edge.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt::detail {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

// An edge of the layered graph: to candidate `to` of a later station, by a Dubins path.
struct Edge {
  int station = 0;
  int to = 0;
  double length = kInfinity;  // infinity once the exact check has rejected it
  bool verified = false;
};

// An edge into a candidate: from candidate `candidate` of station `station`.
struct InEdge {
  int station = 0;
  int candidate = 0;
  const Edge* edge = nullptr;
};

struct Lattice {
  std::vector<std::vector<Pose2>> poses;              // [station][candidate]
  std::vector<std::vector<std::vector<Edge>>> edges;  // [station][candidate] -> edges
  // [station][candidate] -> the edges into it, sources in increasing (station, candidate) order
  std::vector<std::vector<std::vector<InEdge>>> incoming;
  int lookahead = 1;                      // edges reach at most this many stations on
  std::vector<std::vector<double>> cost;  // the shortest path's, [station][candidate]
  std::vector<std::vector<std::pair<int, int>>> parent;
};

/// Fills lattice.incoming from lattice.edges (sources in increasing (station, candidate) order).
inline void index_incoming(Lattice& lattice) {
  const int stations = static_cast<int>(lattice.poses.size());
  lattice.incoming.assign(stations, {});
  for (int k = 0; k < stations; ++k) lattice.incoming[k].resize(lattice.poses[k].size());
  for (int k = 0; k < stations; ++k)
    for (std::size_t c = 0; c < lattice.poses[k].size(); ++c)
      for (const Edge& e : lattice.edges[k][c])
        lattice.incoming[e.station][e.to].push_back(InEdge{k, static_cast<int>(c), &e});
}

// Shortest path by DP over the stations (edges only go forward): each candidate's cost and parent are
// those of the first source, in increasing (station, candidate) order, of least cost through it.
inline void solve_lattice(Lattice& lattice) {
  const int stations = static_cast<int>(lattice.poses.size());
  lattice.cost.assign(stations, {});
  lattice.parent.assign(stations, {});
  for (int k = 0; k < stations; ++k) {
    lattice.cost[k].assign(lattice.poses[k].size(), kInfinity);
    lattice.parent[k].assign(lattice.poses[k].size(), {-1, -1});
  }
  lattice.cost[0][0] = 0.0;
  for (int k = 0; k < stations; ++k)
    for (std::size_t c = 0; c < lattice.poses[k].size(); ++c) {
      const double from = lattice.cost[k][c];
      if (!std::isfinite(from)) continue;
      for (const Edge& e : lattice.edges[k][c]) {
        const double through = from + e.length;
        if (through < lattice.cost[e.station][e.to]) {
          lattice.cost[e.station][e.to] = through;
          lattice.parent[e.station][e.to] = {k, static_cast<int>(c)};
        }
      }
    }
}

// After the edge into `node` from its parent was rejected: the costs and parents solve_lattice() would
// give now. Costs only rise when an edge goes, and a candidate's cost depends only on its parent's
// (another source rising cannot undercut it), so only `node` and the candidates whose parent's cost
// changed are solved again, from their incoming edges in the same order and with the same sums.
// (Solving every station after the edge's source again was 67 % of office_car's initial plan for
// seed 5: 11,359 rejections; about half the candidates after one change cost.)
inline void repair_lattice(Lattice& lattice, std::pair<int, int> node) {
  const int stations = static_cast<int>(lattice.poses.size());
  std::vector<std::vector<char>> changed(stations);
  for (int k = node.first; k < stations; ++k) changed[k].assign(lattice.poses[k].size(), 0);
  for (int k = node.first; k < stations; ++k)
    for (std::size_t c = 0; c < lattice.poses[k].size(); ++c) {
      const std::pair<int, int> parent = lattice.parent[k][c];
      const bool again = (k == node.first && static_cast<int>(c) == node.second) ||
                         (parent.first >= node.first && changed[parent.first][parent.second]);
      if (!again) continue;
      double best = kInfinity;
      std::pair<int, int> from{-1, -1};
      for (const InEdge& in : lattice.incoming[k][c]) {
        const double source = lattice.cost[in.station][in.candidate];
        if (!std::isfinite(source)) continue;
        const double through = source + in.edge->length;
        if (through < best) {
          best = through;
          from = {in.station, in.candidate};
        }
      }
      changed[k][c] = best != lattice.cost[k][c];
      lattice.cost[k][c] = best;
      lattice.parent[k][c] = from;
    }
}

// The route to the goal station's cheapest candidate by the parents (candidate index per station, goal
// last); empty when the goal is unreachable.
inline std::vector<std::pair<int, int>> shortest_route(const Lattice& lattice) {
  const int stations = static_cast<int>(lattice.poses.size());
  const auto& goal_costs = lattice.cost.back();
  const auto best = std::min_element(goal_costs.begin(), goal_costs.end());
  if (best == goal_costs.end() || !std::isfinite(*best)) return {};
  std::vector<std::pair<int, int>> route{{stations - 1, static_cast<int>(best - goal_costs.begin())}};
  while (route.back().first != 0) route.push_back(lattice.parent[route.back().first][route.back().second]);
  std::reverse(route.begin(), route.end());
  return route;
}

}  // namespace amrrt::detail
