#pragma once
/// @file
/// Drawing helpers shared by the apps that plot speed profiles (amrrt_speed, amrrt_motion).

#include <vector>

#include "amrrt/scene/geometry.hpp"
#include "amrrt/speed_planning/speed_profile.hpp"

namespace amrrt::apps {

/// The s(t) curve of a chain of constant-acceleration pieces as points (t seconds, s metres),
/// each piece sampled at most 0.05 s apart with both of its ends, for an SvgPlot polyline.
std::vector<Vec2> st_curve(const std::vector<SpeedPiece>& pieces);

}  // namespace amrrt::apps
