#pragma once
/// @file
/// A covering set of disks for a robot footprint, as Apollo and Autoware use for clearance
/// costs: a rectangle of length l and width w is cut along its axis into n equal pieces, each
/// covered by the disk about its centre of radius sqrt((l / 2n)^2 + (w / 2)^2) (the piece's
/// half-diagonal). The union of the disks contains the rectangle, so a pose whose every disk
/// centre has point clearance above its radius is collision-free; the disks stick out of the
/// rectangle's long sides by at most r - w / 2. A disk footprint is its own cover.
///
/// Units: metres. Disk centres in the body frame (x forward, y left) about the reference point.

#include <vector>

#include "amrrt/scene/scene.hpp"

namespace amrrt {

/// One covering disk: centre in the body frame and radius, metres.
struct CoverDisk {
  Vec2 center = Vec2::Zero();
  double radius = 0.0;
};

/// Most covering disks of a rectangle, given or derived.
inline constexpr int kMaxCoverDisks = 1000;

/// The covering disks of `footprint`, rear to front for a rectangle. `disks` = n for a
/// rectangle (>= 1); 0 derives it: the smallest n whose radius is at most 1.2 w / 2 (for a
/// 4.4 x 1.8 m car n = 4, r = 1.055 m), at most kMaxCoverDisks (a rectangle over ~660 widths
/// long gets larger disks). A disk footprint gives one disk at its reference point.
/// @throws std::invalid_argument for a negative `disks`, more than 1000, or a footprint with a
/// non-positive size.
std::vector<CoverDisk> footprint_cover(const Footprint& footprint, int disks = 0);

}  // namespace amrrt
