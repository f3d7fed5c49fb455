// The guided Dubins search's lattice (src/path_planning/guided_dubins_lattice.hpp): a solution repaired
// after rejected edges against the oracle, the whole lattice solved again from scratch.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "path_planning/guided_dubins_lattice.hpp"

namespace amrrt::detail {
namespace {

// A lattice of `stations` stations (one start candidate, then 1-6 candidates each) with forward edges
// up to `lookahead` stations on. Lengths are whole numbers 1-4, so that many routes tie exactly and the
// first-source order decides; about one edge in five is left out.
Lattice random_lattice(std::mt19937_64& rng, int stations, int lookahead) {
  Lattice lattice;
  lattice.lookahead = lookahead;
  std::uniform_int_distribution<int> count(1, 6), length(1, 4), keep(0, 4);
  lattice.poses.push_back({Pose2{}});
  for (int k = 1; k < stations; ++k)
    lattice.poses.emplace_back(static_cast<std::size_t>(count(rng)), Pose2{});
  lattice.edges.resize(stations);
  for (int k = 0; k < stations; ++k) {
    lattice.edges[k].resize(lattice.poses[k].size());
    for (std::size_t c = 0; c < lattice.poses[k].size(); ++c)
      for (int j = k + 1; j <= std::min(k + lookahead, stations - 1); ++j)
        for (std::size_t d = 0; d < lattice.poses[j].size(); ++d)
          if (keep(rng) != 0)
            lattice.edges[k][c].push_back(
                Edge{j, static_cast<int>(d), static_cast<double>(length(rng)), false});
  }
  index_incoming(lattice);
  return lattice;
}

Edge& edge_into(Lattice& lattice, std::pair<int, int> from, std::pair<int, int> to) {
  for (Edge& e : lattice.edges[from.first][from.second])
    if (e.station == to.first && e.to == to.second) return e;
  ADD_FAILURE() << "no edge";
  return lattice.edges[from.first][from.second].front();
}

TEST(GuidedDubinsLattice, RepairEqualsSolvingAgain) {
  // Rejecting the route's edges one after another, as the lazy search does (each the parent edge of
  // its target), and now and then the parent edge of any reachable candidate: after each repair the
  // costs and parents are bit for bit those of solving the lattice again, and so is the route.
  std::mt19937_64 rng(20261222);
  int repairs = 0, changed_parents = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int stations = 3 + trial % 14, lookahead = 1 + trial % 3;
    Lattice lattice = random_lattice(rng, stations, lookahead);
    solve_lattice(lattice);
    for (int step = 0; step < 40; ++step) {
      std::pair<int, int> to{-1, -1};
      if (step % 4 != 3) {
        const std::vector<std::pair<int, int>> route = shortest_route(lattice);
        if (route.size() < 2) break;
        to = route[1 + rng() % (route.size() - 1)];
      } else {  // a reachable candidate off the route, if any
        std::vector<std::pair<int, int>> reachable;
        for (int k = 1; k < stations; ++k)
          for (std::size_t c = 0; c < lattice.poses[k].size(); ++c)
            if (lattice.parent[k][c].first >= 0) reachable.emplace_back(k, static_cast<int>(c));
        if (reachable.empty()) break;
        to = reachable[rng() % reachable.size()];
      }
      const std::pair<int, int> from = lattice.parent[to.first][to.second];
      edge_into(lattice, from, to).length = kInfinity;
      const auto parents_before = lattice.parent;
      repair_lattice(lattice, to);
      ++repairs;
      changed_parents += lattice.parent != parents_before;

      Lattice oracle;  // the same lattice, edges and all, solved from scratch
      oracle.poses = lattice.poses;
      oracle.edges = lattice.edges;
      oracle.lookahead = lattice.lookahead;
      solve_lattice(oracle);
      ASSERT_EQ(lattice.cost, oracle.cost) << "trial " << trial << ", step " << step;
      ASSERT_EQ(lattice.parent, oracle.parent) << "trial " << trial << ", step " << step;
      ASSERT_EQ(shortest_route(lattice), shortest_route(oracle)) << "trial " << trial << ", step " << step;
    }
  }
  EXPECT_GT(repairs, 2000);          // the trials do reject edges
  EXPECT_GT(changed_parents, 1000);  // and most rejections move the solution
}

}  // namespace
}  // namespace amrrt::detail
