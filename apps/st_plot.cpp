#include "st_plot.hpp"

#include <algorithm>
#include <cmath>

#include "support/checked_int.hpp"

namespace amrrt::apps {

std::vector<Vec2> st_curve(const std::vector<SpeedPiece>& pieces) {
  std::vector<Vec2> points;
  for (const SpeedPiece& p : pieces) {
    const int n = std::max(1, detail::checked_int(std::ceil(p.duration / 0.05), "st_plot: n"));
    for (int i = 0; i <= n; ++i) {
      const double t = p.t0 + p.duration * i / n;
      points.emplace_back(t, p.s_at(t));
    }
  }
  return points;
}

}  // namespace amrrt::apps
