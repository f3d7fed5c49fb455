#include "amrrt/speed_planning/reference_line.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace amrrt {

ReferenceLine::ReferenceLine(const std::vector<Vec2>& points, double curvature_window_m)
    : window_(curvature_window_m) {
  if (!(curvature_window_m > 0.0) || !std::isfinite(curvature_window_m))
    throw std::invalid_argument("ReferenceLine: curvature window must be positive, got " +
                                std::to_string(curvature_window_m));
  for (const Vec2& p : points) {
    if (!p.allFinite()) throw std::invalid_argument("ReferenceLine: a point is not finite");
    if (vertices_.empty() || (p - vertices_.back()).norm() > 1e-12) vertices_.push_back(p);
  }
  if (vertices_.size() < 2)
    throw std::invalid_argument("ReferenceLine: needs at least two distinct points, got " +
                                std::to_string(vertices_.size()));

  set_arc_lengths();
  const double total = cumulative_s_.back();
  const Vec2 first = vertices_[1] - vertices_[0];
  initial_heading_ = std::atan2(first.y(), first.x());

  // Each interior vertex contributes turn / width on its (clipped) window: a sweep over the
  // window ends gives the piecewise-constant sum.
  std::vector<std::pair<double, double>> events;  // (s, change of kappa)
  for (size_t i = 1; i + 1 < vertices_.size(); ++i) {
    const Vec2 in = vertices_[i] - vertices_[i - 1];
    const Vec2 out = vertices_[i + 1] - vertices_[i];
    const double turn = std::atan2(cross(in, out), in.dot(out));
    if (turn == 0.0) continue;
    const double lo = std::max(0.0, cumulative_s_[i] - 0.5 * window_);
    const double hi = std::min(total, cumulative_s_[i] + 0.5 * window_);
    const double density = turn / (hi - lo);
    events.emplace_back(lo, density);
    events.emplace_back(hi, -density);
  }
  std::sort(events.begin(), events.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  breakpoints_.push_back(0.0);
  step_curvature_.push_back(0.0);
  double kappa = 0.0;
  for (size_t e = 0; e < events.size();) {
    const double s = events[e].first;
    while (e < events.size() && events[e].first == s) kappa += events[e++].second;
    if (s <= breakpoints_.back()) {
      step_curvature_.back() = kappa;
    } else if (s < total) {
      breakpoints_.push_back(s);
      step_curvature_.push_back(kappa);
    }
  }
  breakpoints_.push_back(total);
  finish_steps();
}

ReferenceLine::ReferenceLine(const std::vector<Vec2>& points, const std::vector<double>& curvatures) {
  if (points.size() != curvatures.size())
    throw std::invalid_argument("ReferenceLine: " + std::to_string(points.size()) + " points but " +
                                std::to_string(curvatures.size()) + " curvatures");
  std::vector<double> kappa;
  vertices_.reserve(points.size());
  kappa.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw std::invalid_argument("ReferenceLine: a point is not finite");
    if (!std::isfinite(curvatures[i]))
      throw std::invalid_argument("ReferenceLine: a curvature is not finite");
    if (vertices_.empty() || (points[i] - vertices_.back()).norm() > 1e-12) {
      vertices_.push_back(points[i]);
      kappa.push_back(curvatures[i]);
    }
  }
  if (vertices_.size() < 2)
    throw std::invalid_argument("ReferenceLine: needs at least two distinct points, got " +
                                std::to_string(vertices_.size()));
  set_arc_lengths();
  const size_t n = vertices_.size();
  auto direction = [](const Vec2& d) { return std::atan2(d.y(), d.x()); };
  vertex_heading_.resize(n);
  for (size_t i = 1; i + 1 < n; ++i) vertex_heading_[i] = direction(vertices_[i + 1] - vertices_[i - 1]);
  // A chord's direction is the tangent's at its middle; the ends are turned back by half a chord.
  const double first_chord = cumulative_s_[1], last_chord = cumulative_s_[n - 1] - cumulative_s_[n - 2];
  vertex_heading_[0] = direction(vertices_[1] - vertices_[0]) - 0.5 * kappa[0] * first_chord;
  vertex_heading_[n - 1] = direction(vertices_[n - 1] - vertices_[n - 2]) + 0.5 * kappa[n - 1] * last_chord;
  for (size_t i = 1; i < n; ++i)
    vertex_heading_[i] = vertex_heading_[i - 1] + wrap_angle(vertex_heading_[i] - vertex_heading_[i - 1]);
  breakpoints_ = cumulative_s_;
  step_curvature_.reserve(n - 1);
  for (size_t i = 0; i + 1 < n; ++i)
    step_curvature_.push_back(std::abs(kappa[i]) >= std::abs(kappa[i + 1]) ? kappa[i] : kappa[i + 1]);
  finish_steps();
}

void ReferenceLine::set_arc_lengths() {
  cumulative_s_.reserve(vertices_.size());
  cumulative_s_.assign(1, 0.0);
  for (size_t i = 1; i < vertices_.size(); ++i)
    cumulative_s_.push_back(cumulative_s_.back() + (vertices_[i] - vertices_[i - 1]).norm());
}

void ReferenceLine::finish_steps() {
  heading_at_break_.reserve(step_curvature_.size() + 1);
  heading_at_break_.assign(1, 0.0);
  for (size_t k = 0; k < step_curvature_.size(); ++k) {
    heading_at_break_.push_back(heading_at_break_.back() +
                                step_curvature_[k] * (breakpoints_[k + 1] - breakpoints_[k]));
    max_abs_curvature_ = std::max(max_abs_curvature_, std::abs(step_curvature_[k]));
  }
}

ReferenceLine ReferenceLine::from_curve(const std::function<Vec2(double)>& curve, double u_begin,
                                        double u_end, int samples, double curvature_window_m) {
  if (samples < 2) throw std::invalid_argument("ReferenceLine::from_curve: needs at least 2 samples");
  if (!(u_end > u_begin)) throw std::invalid_argument("ReferenceLine::from_curve: needs u_end > u_begin");
  std::vector<Vec2> points;
  points.reserve(static_cast<size_t>(samples));
  for (int i = 0; i < samples; ++i) points.push_back(curve(u_begin + (u_end - u_begin) * i / (samples - 1)));
  return ReferenceLine(points, curvature_window_m);
}

size_t ReferenceLine::segment_index(double s) const {
  const auto it = std::upper_bound(cumulative_s_.begin(), cumulative_s_.end(), s);
  const size_t i = static_cast<size_t>(std::distance(cumulative_s_.begin(), it));
  return std::clamp<size_t>(i == 0 ? 0 : i - 1, 0, vertices_.size() - 2);
}

size_t ReferenceLine::step_index(double s) const {
  const auto it = std::upper_bound(breakpoints_.begin(), breakpoints_.end(), s);
  const size_t k = static_cast<size_t>(std::distance(breakpoints_.begin(), it));
  return std::clamp<size_t>(k == 0 ? 0 : k - 1, 0, step_curvature_.size() - 1);
}

Vec2 ReferenceLine::point_at(double s) const {
  s = std::clamp(s, 0.0, length());
  const size_t i = segment_index(s);
  const double seg = cumulative_s_[i + 1] - cumulative_s_[i];
  const double u = (s - cumulative_s_[i]) / seg;
  return vertices_[i] + u * (vertices_[i + 1] - vertices_[i]);
}

double ReferenceLine::heading_at(double s) const {
  s = std::clamp(s, 0.0, length());
  if (!vertex_heading_.empty()) {
    const size_t i = segment_index(s);
    const double u = (s - cumulative_s_[i]) / (cumulative_s_[i + 1] - cumulative_s_[i]);
    return wrap_angle(vertex_heading_[i] + u * (vertex_heading_[i + 1] - vertex_heading_[i]));
  }
  const size_t k = step_index(s);
  return wrap_angle(initial_heading_ + heading_at_break_[k] + step_curvature_[k] * (s - breakpoints_[k]));
}

Pose2 ReferenceLine::pose_at(double s) const {
  const Vec2 p = point_at(s);
  return {p.x(), p.y(), heading_at(s)};
}

double ReferenceLine::curvature_at(double s) const {
  return step_curvature_[step_index(std::clamp(s, 0.0, length()))];
}

double ReferenceLine::max_abs_curvature(double s0, double s1) const {
  // The steps curvature_steps(s0, s1) lists, without building the list (the s-t space asks once per s
  // sample).
  s0 = std::clamp(s0, 0.0, length());
  s1 = std::clamp(s1, s0, length());
  double m = 0.0;
  for (size_t k = step_index(s0); k < step_curvature_.size() && breakpoints_[k] <= s1; ++k) {
    m = std::max(m, std::abs(step_curvature_[k]));
    if (breakpoints_[k + 1] >= s1) break;
  }
  return m;
}

std::vector<ReferenceLine::CurvatureStep> ReferenceLine::curvature_steps(double s0, double s1) const {
  s0 = std::clamp(s0, 0.0, length());
  s1 = std::clamp(s1, s0, length());
  std::vector<CurvatureStep> steps;
  for (size_t k = step_index(s0); k < step_curvature_.size(); ++k) {
    if (breakpoints_[k] > s1) break;
    steps.push_back({std::max(s0, breakpoints_[k]), std::min(s1, breakpoints_[k + 1]), step_curvature_[k]});
    if (breakpoints_[k + 1] >= s1) break;
  }
  return steps;
}

double ReferenceLine::project(const Vec2& point) const {
  double best_distance = std::numeric_limits<double>::infinity();
  double best_s = 0.0;
  for (size_t i = 0; i + 1 < vertices_.size(); ++i) {
    const Vec2 ab = vertices_[i + 1] - vertices_[i];
    const double u = std::clamp((point - vertices_[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d = (vertices_[i] + u * ab - point).norm();
    if (d < best_distance) {
      best_distance = d;
      best_s = cumulative_s_[i] + u * ab.norm();
    }
  }
  return best_s;
}

}  // namespace amrrt
