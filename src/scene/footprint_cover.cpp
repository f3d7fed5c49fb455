#include "amrrt/scene/footprint_cover.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace amrrt {

std::vector<CoverDisk> footprint_cover(const Footprint& footprint, int disks) {
  if (disks < 0 || disks > kMaxCoverDisks)
    throw std::invalid_argument("footprint_cover: disks must be in 0..1000, got " + std::to_string(disks));
  if (footprint.is_disk()) {
    if (!(footprint.radius > 0.0))
      throw std::invalid_argument("footprint_cover: the disk radius must be > 0");
    return {CoverDisk{Vec2::Zero(), footprint.radius}};
  }
  const double l = footprint.length, w = footprint.width;
  if (!(l > 0.0) || !(w > 0.0) || !std::isfinite(l) || !std::isfinite(w))
    throw std::invalid_argument("footprint_cover: the rectangle's length and width must be > 0 and finite");
  // r <= 1.2 w / 2  <=>  l / 2n <= sqrt(1.2^2 - 1) w / 2.
  // At most 1000 derived disks, counted in doubles: a 1e5 x 1e-6 m rectangle (sizes in range) asked for
  // 1.5e11, past an int; fewer disks are larger and still cover it.
  const int n = disks > 0 ? disks
                          : static_cast<int>(std::clamp(std::ceil(l / (std::sqrt(1.2 * 1.2 - 1.0) * w)), 1.0,
                                                        static_cast<double>(kMaxCoverDisks)));
  const double piece = l / n;
  const double radius = std::hypot(0.5 * piece, 0.5 * w);
  std::vector<CoverDisk> cover;
  for (int k = 0; k < n; ++k)
    cover.push_back({footprint.center_offset + Vec2(-0.5 * l + (k + 0.5) * piece, 0.0), radius});
  return cover;
}

}  // namespace amrrt
