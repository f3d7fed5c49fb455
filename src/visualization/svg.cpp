#include "amrrt/visualization/svg.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "amrrt/scene/grid_map.hpp"

namespace amrrt {
namespace {

constexpr double kLegendFontPx = 13.0;
constexpr double kLegendRowPx = 20.0;
constexpr double kLegendSamplePx = 26.0;
// Rough advance of a sans-serif glyph relative to the font size; enough to size boxes.
constexpr double kGlyphWidthPerFontPx = 0.6;
// An occupancy grid is drawn as row runs of occupied blocks, at most this many (~2 MB of path data).
constexpr size_t kMaxDrawnGridRuns = 50000;

// Pixel values rounded to 0.01 px, without trailing zeros: compact and exact enough.
std::string num(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("svg: non-finite coordinate or size");
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.2f", std::round(value * 100.0) / 100.0);
  std::string s = buffer;
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string escape_xml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 forbids most control characters even when escaped.
        out += (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') ? ' ' : c;
    }
  }
  return out;
}

std::string attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + escape_xml(value) + "\"";
}
std::string attr(const char* name, double value) {
  return std::string(" ") + name + "=\"" + num(value) + "\"";
}

std::string style_attrs(const SvgStyle& style) {
  if (!(style.stroke_width_px >= 0.0) || !std::isfinite(style.stroke_width_px))
    throw std::invalid_argument("svg: stroke width must be finite and >= 0");
  if (!(style.opacity >= 0.0 && style.opacity <= 1.0))
    throw std::invalid_argument("svg: opacity must be in [0, 1]");
  std::string s = attr("fill", style.fill) + attr("stroke", style.stroke);
  if (style.stroke != "none") s += attr("stroke-width", style.stroke_width_px);
  if (!style.dash.empty()) s += attr("stroke-dasharray", style.dash);
  if (style.opacity < 1.0) s += attr("opacity", style.opacity);
  return s;
}

std::string points_attr(const std::vector<Vec2>& pixels) {
  std::string s = " points=\"";
  for (size_t i = 0; i < pixels.size(); ++i) {
    if (i > 0) s += ' ';
    s += num(pixels[i].x()) + "," + num(pixels[i].y());
  }
  return s + "\"";
}

// Closes an element, with a <title> child (a tooltip in viewers) when one is given.
std::string close_element(const char* tag, const std::string& tooltip) {
  if (tooltip.empty()) return "/>\n";
  return "><title>" + escape_xml(tooltip) + "</title></" + tag + ">\n";
}

std::string text_element(const Vec2& pixel, const std::string& text, double font_px,
                         const std::string& colour, const char* anchor = "start") {
  std::string s = "<text" + attr("x", pixel.x()) + attr("y", pixel.y()) + attr("font-size", font_px) +
                  attr("fill", colour);
  if (std::strcmp(anchor, "start") != 0) s += attr("text-anchor", anchor);
  return s + ">" + escape_xml(text) + "</text>\n";
}

std::string svg_open(double width, double height) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<svg xmlns=\"http://www.w3.org/2000/svg\"" +
         attr("width", width) + attr("height", height) + " viewBox=\"0 0 " + num(width) + " " + num(height) +
         "\" font-family=\"sans-serif\" stroke-linejoin=\"round\" stroke-linecap=\"round\">\n" +
         "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
}

std::string clip_path_def(const char* id, double x, double y, double width, double height) {
  return std::string("<defs><clipPath id=\"") + id + "\"><rect" + attr("x", x) + attr("y", y) +
         attr("width", width) + attr("height", height) + "/></clipPath></defs>\n";
}

// Legend rows starting at pixel (x, y) of the first row's centre line.
std::string legend_rows(const std::vector<std::pair<std::string, SvgStyle>>& entries, double x, double y) {
  std::string s;
  for (const auto& [label, style] : entries) {
    if (style.fill != "none") {
      s += "<rect" + attr("x", x) + attr("y", y - 5.0) + attr("width", kLegendSamplePx) +
           attr("height", 10.0) + style_attrs(style) + "/>\n";
    } else {
      s += "<line" + attr("x1", x) + attr("y1", y) + attr("x2", x + kLegendSamplePx) + attr("y2", y) +
           style_attrs(style) + "/>\n";
    }
    s += text_element({x + kLegendSamplePx + 6.0, y + 0.35 * kLegendFontPx}, label, kLegendFontPx, "black");
    y += kLegendRowPx;
  }
  return s;
}

double legend_text_width(const std::vector<std::pair<std::string, SvgStyle>>& entries) {
  size_t longest = 0;
  for (const auto& entry : entries) longest = std::max(longest, entry.first.size());
  return kLegendSamplePx + 6.0 + static_cast<double>(longest) * kGlyphWidthPerFontPx * kLegendFontPx;
}

void write_text_file(const std::string& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot open '" + path + "' for writing: " + std::strerror(errno));
  out << content;
  out.close();
  if (!out) throw std::runtime_error("failed to write '" + path + "'");
}

// Times at which a trajectory's position bends within (t0, t1), plus both ends: pose_at is
// linear in between, so the polyline through them is the trajectory exactly.
std::vector<double> trajectory_breakpoints(const Trajectory& trajectory, double t0, double t1) {
  std::vector<double> times{t0};
  auto add_inner = [&](double t) {
    if (t > t0 && t < t1) times.push_back(t);
  };
  if (trajectory.kind == Trajectory::Kind::ConstantVelocity) {
    add_inner(trajectory.start_time);
  } else {
    for (const auto& waypoint : trajectory.waypoints) add_inner(waypoint.t);
  }
  if (t1 > t0) times.push_back(t1);
  return times;
}

// Occupied cells of a grid as runs along rows, in blocks of `block` x `block` cells: the smallest
// power of two for which at most max_runs runs remain. A block is occupied when any of its cells is,
// so a coarse picture never hides an obstacle.
struct BlockRun {
  int row = 0, begin = 0, end = 0;  // block row, block columns [begin, end)
};
struct BlockRuns {
  int block = 1;
  std::vector<BlockRun> runs;
};

BlockRuns occupied_block_runs(const OccupancyGrid& grid, size_t max_runs) {
  std::vector<uint8_t> level = grid.occupied;
  size_t width = static_cast<size_t>(grid.width), height = static_cast<size_t>(grid.height);
  for (int block = 1;; block *= 2) {
    BlockRuns result{block, {}};
    bool too_many = false;
    for (size_t y = 0; y < height && !too_many; ++y) {
      const uint8_t* row = level.data() + y * width;
      for (size_t x = 0; x < width;) {
        if (row[x] == 0) {
          ++x;
          continue;
        }
        size_t end = x;
        while (end < width && row[end] != 0) ++end;
        result.runs.push_back({static_cast<int>(y), static_cast<int>(x), static_cast<int>(end)});
        too_many = result.runs.size() > max_runs;
        if (too_many) break;
        x = end;
      }
    }
    if (!too_many) return result;
    const size_t coarse_width = (width + 1) / 2, coarse_height = (height + 1) / 2;
    std::vector<uint8_t> coarse(coarse_width * coarse_height, 0);
    for (size_t y = 0; y < height; ++y)
      for (size_t x = 0; x < width; ++x) coarse[(y / 2) * coarse_width + x / 2] |= level[y * width + x];
    level.swap(coarse);
    width = coarse_width;
    height = coarse_height;
  }
}

}  // namespace

// ------------------------------------------------------------------------------------------
// SvgCanvas

SvgCanvas::SvgCanvas(const Bounds2& view, double pixels_per_metre, double margin_px)
    : view_(view), pixels_per_metre_(pixels_per_metre), margin_px_(margin_px) {
  if (!(view.width() > 0.0 && view.height() > 0.0))
    throw std::invalid_argument("SvgCanvas: empty view rectangle");
  if (!(pixels_per_metre > 0.0) || !std::isfinite(pixels_per_metre))
    throw std::invalid_argument("SvgCanvas: pixels_per_metre must be finite and > 0");
  if (!(margin_px >= 0.0) || !std::isfinite(margin_px))
    throw std::invalid_argument("SvgCanvas: margin_px must be finite and >= 0");
}

Vec2 SvgCanvas::to_pixels(const Vec2& world) const {
  return {margin_px_ + (world.x() - view_.min.x()) * pixels_per_metre_,
          margin_px_ + (view_.max.y() - world.y()) * pixels_per_metre_};
}

double SvgCanvas::legend_width_px() const {
  return legend_.empty() ? 0.0 : legend_text_width(legend_) + margin_px_;
}

double SvgCanvas::width_px() const {
  return 2.0 * margin_px_ + view_.width() * pixels_per_metre_ + legend_width_px();
}

double SvgCanvas::height_px() const {
  const double legend_height = static_cast<double>(legend_.size()) * kLegendRowPx + 2.0 * margin_px_;
  return std::max(2.0 * margin_px_ + view_.height() * pixels_per_metre_, legend_height);
}

void SvgCanvas::append(SvgLayer layer, const std::string& element) {
  layers_[static_cast<size_t>(layer)] += element;
}

std::string SvgCanvas::shape_element(const Shape& shape, const SvgStyle& style, const std::string& css_class,
                                     const std::string& tooltip) const {
  const std::string class_attr = css_class.empty() ? "" : attr("class", css_class);
  if (const auto* circle = std::get_if<Circle>(&shape)) {
    const Vec2 c = to_pixels(circle->center);
    return "<circle" + class_attr + attr("cx", c.x()) + attr("cy", c.y()) +
           attr("r", circle->radius * pixels_per_metre_) + style_attrs(style) +
           close_element("circle", tooltip);
  }
  std::vector<Vec2> pixels;
  for (const Vec2& v : shape_vertices(shape)) pixels.push_back(to_pixels(v));
  return "<polygon" + class_attr + points_attr(pixels) + style_attrs(style) +
         close_element("polygon", tooltip);
}

void SvgCanvas::draw_shape(const Shape& shape, const SvgStyle& style, SvgLayer layer,
                           const std::string& tooltip) {
  append(layer, shape_element(shape, style, "", tooltip));
}

void SvgCanvas::draw_scene(const Scene& scene, double time_s, double horizon_s) {
  if (!(horizon_s >= 0.0)) throw std::invalid_argument("SvgCanvas::draw_scene: horizon must be >= 0");
  const SvgStyle obstacle_style = SvgStyle::filled("#6b7280", 1.0, "#374151", 1.0);
  const SvgStyle dynamic_style = SvgStyle::filled("#f59e0b", 0.75, "#b45309", 1.0);
  const SvgStyle start_style = SvgStyle::filled("#16a34a", 0.45, "#15803d", 1.5);
  const SvgStyle goal_style = SvgStyle::filled("#dc2626", 0.35, "#b91c1c", 1.5);

  const Vec2 corner = to_pixels({scene.bounds.min.x(), scene.bounds.max.y()});
  append(SvgLayer::Scene, "<rect class=\"bounds\"" + attr("x", corner.x()) + attr("y", corner.y()) +
                              attr("width", scene.bounds.width() * pixels_per_metre_) +
                              attr("height", scene.bounds.height() * pixels_per_metre_) +
                              style_attrs(SvgStyle::line("#111827", 2.0)) + "/>\n");

  for (const auto& obstacle : scene.obstacles)
    append(SvgLayer::Scene, shape_element(obstacle.shape, obstacle_style, "obstacle", obstacle.name));

  if (scene.occupancy) {
    const OccupancyGrid& grid = *scene.occupancy;
    const BlockRuns blocks = occupied_block_runs(grid, kMaxDrawnGridRuns);
    const double side = blocks.block * grid.resolution;
    const Bounds2 extent = grid.extent();
    std::string d;
    for (const BlockRun& run : blocks.runs) {
      const Vec2 top_left = to_pixels({grid.origin.x() + run.begin * side,
                                       std::min(extent.max.y(), grid.origin.y() + (run.row + 1) * side)});
      const Vec2 bottom_right = to_pixels(
          {std::min(extent.max.x(), grid.origin.x() + run.end * side), grid.origin.y() + run.row * side});
      d += "M" + num(top_left.x()) + " " + num(top_left.y()) + "H" + num(bottom_right.x()) + "V" +
           num(bottom_right.y()) + "H" + num(top_left.x()) + "Z";
    }
    char resolution[32];
    std::snprintf(resolution, sizeof resolution, "%g", grid.resolution);
    std::string tooltip = "occupancy grid " + std::to_string(grid.width) + " x " +
                          std::to_string(grid.height) + " cells of " + resolution + " m";
    if (blocks.block > 1)
      tooltip += ", drawn in blocks of " + std::to_string(blocks.block) + " x " +
                 std::to_string(blocks.block) +
                 " cells (a block is filled when any of its cells is occupied)";
    if (!d.empty())
      append(SvgLayer::Scene, "<path class=\"occupancy\"" + attr("d", d) +
                                  style_attrs(SvgStyle::filled("#6b7280", 1.0)) +
                                  close_element("path", tooltip));
  }

  for (const auto& dynamic : scene.dynamic_obstacles) {
    std::vector<Vec2> track;
    for (double t : trajectory_breakpoints(dynamic.trajectory, time_s, time_s + horizon_s))
      track.push_back(to_pixels(dynamic.trajectory.pose_at(t).position()));
    append(SvgLayer::Scene, "<polyline class=\"trajectory\"" + points_attr(track) +
                                style_attrs(SvgStyle::line("#b45309", 1.5, "6 4")) + "/>\n");
    append(SvgLayer::Scene, shape_element(dynamic.footprint.at(dynamic.trajectory.pose_at(time_s)),
                                          dynamic_style, "dynamic-obstacle", dynamic.name));
  }

  // Arrows long enough to read beside the footprint, but not dominating a small robot.
  const double arrow_m = std::max(2.5 * scene.robot.bounding_radius(),
                                  0.03 * std::min(scene.bounds.width(), scene.bounds.height()));
  auto draw_pose = [&](const Pose2& pose, const SvgStyle& style, const std::string& name) {
    append(SvgLayer::Scene, shape_element(scene.robot.at(pose), style, "robot", name));
    const Vec2 base = pose.position();
    const Vec2 tip = base + arrow_m * heading_vector(pose.heading);
    const Vec2 left = tip - 0.35 * arrow_m * heading_vector(pose.heading + 0.45);
    const Vec2 right = tip - 0.35 * arrow_m * heading_vector(pose.heading - 0.45);
    const Vec2 b = to_pixels(base), t = to_pixels(tip);
    append(SvgLayer::Scene, "<line" + attr("x1", b.x()) + attr("y1", b.y()) + attr("x2", t.x()) +
                                attr("y2", t.y()) + style_attrs(SvgStyle::line(style.stroke, 2.0)) + "/>\n");
    append(SvgLayer::Scene, "<polygon" + points_attr({t, to_pixels(left), to_pixels(right)}) +
                                style_attrs(SvgStyle::filled(style.stroke)) + "/>\n");
  };
  if (scene.goal_tolerance > 0.0) {
    const Vec2 g = to_pixels(scene.goal.position());
    append(SvgLayer::Scene, "<circle class=\"goal-tolerance\"" + attr("cx", g.x()) + attr("cy", g.y()) +
                                attr("r", scene.goal_tolerance * pixels_per_metre_) +
                                style_attrs(SvgStyle::line("#b91c1c", 1.0, "3 2")) + "/>\n");
  }
  draw_pose(scene.goal, goal_style, "goal");
  draw_pose(scene.start, start_style, "start");
}

void SvgCanvas::draw_tree(const std::vector<std::pair<Vec2, Vec2>>& edges, const SvgStyle& style) {
  if (edges.empty()) return;
  // One path element for the whole tree: thousands of <line>s make viewers crawl.
  std::string d;
  for (const auto& [from, to] : edges) {
    const Vec2 a = to_pixels(from), b = to_pixels(to);
    d += "M" + num(a.x()) + " " + num(a.y()) + "L" + num(b.x()) + " " + num(b.y());
  }
  append(SvgLayer::Tree, "<path class=\"tree\" d=\"" + d + "\"" + style_attrs(style) + "/>\n");
}

void SvgCanvas::draw_path(const std::vector<Vec2>& points, const SvgStyle& style, const std::string& label,
                          SvgLayer layer) {
  if (!label.empty()) add_legend(label, style);
  if (points.empty()) return;
  std::vector<Vec2> pixels;
  for (const Vec2& p : points) pixels.push_back(to_pixels(p));
  append(layer, "<polyline" + points_attr(pixels) + style_attrs(style) + close_element("polyline", label));
}

void SvgCanvas::draw_points(const std::vector<Vec2>& points, double radius_px, const SvgStyle& style,
                            SvgLayer layer) {
  if (!(radius_px > 0.0)) throw std::invalid_argument("SvgCanvas::draw_points: radius must be > 0");
  for (const Vec2& p : points) {
    const Vec2 c = to_pixels(p);
    append(layer, "<circle" + attr("cx", c.x()) + attr("cy", c.y()) + attr("r", radius_px) +
                      style_attrs(style) + "/>\n");
  }
}

void SvgCanvas::draw_text(const Vec2& position, const std::string& text, double font_size_px,
                          const std::string& colour) {
  if (!(font_size_px > 0.0)) throw std::invalid_argument("SvgCanvas::draw_text: font size must be > 0");
  append(SvgLayer::Labels, text_element(to_pixels(position), text, font_size_px, colour));
}

void SvgCanvas::add_legend(const std::string& label, const SvgStyle& style) {
  style_attrs(style);  // validates now, where the caller can still tell which style was bad
  legend_.emplace_back(label, style);
}

std::string SvgCanvas::str() const {
  static const std::array<const char*, 5> kLayerIds = {"scene", "tree", "reference", "paths", "labels"};
  // The clip rectangle is the view plus a few pixels so that a border stroke on it stays whole.
  const double clip_pad = std::min(3.0, margin_px_);
  std::string s = svg_open(width_px(), height_px());
  s += clip_path_def("view", margin_px_ - clip_pad, margin_px_ - clip_pad,
                     view_.width() * pixels_per_metre_ + 2.0 * clip_pad,
                     view_.height() * pixels_per_metre_ + 2.0 * clip_pad);
  for (size_t i = 0; i < layers_.size(); ++i) {
    const bool clipped = static_cast<SvgLayer>(i) != SvgLayer::Labels;
    s += std::string("<g id=\"") + kLayerIds[i] + "\"" + (clipped ? " clip-path=\"url(#view)\"" : "") + ">\n";
    s += layers_[i];
    if (static_cast<SvgLayer>(i) == SvgLayer::Labels && !legend_.empty())
      s += "<g id=\"legend\">\n" +
           legend_rows(legend_, 2.0 * margin_px_ + view_.width() * pixels_per_metre_, margin_px_ + 10.0) +
           "</g>\n";
    s += "</g>\n";
  }
  return s + "</svg>\n";
}

void SvgCanvas::write(const std::string& path) const { write_text_file(path, str()); }

// ------------------------------------------------------------------------------------------
// SvgPlot

namespace {

// Margins around the plot area, pixels (title: the extra top margin of a titled plot).
struct PlotMargins {
  double left, right, bottom, top, title;
};
constexpr PlotMargins kPlotMargin{64.0, 16.0, 48.0, 16.0, 24.0};
constexpr double kTickFontPx = 12.0;

// Tick positions at a 1-2-5 step giving roughly six intervals over [lo, hi].
std::vector<double> nice_ticks(double lo, double hi) {
  const double raw = (hi - lo) / 6.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double n = raw / magnitude;
  const double step = (n < 1.5 ? 1.0 : n < 3.5 ? 2.0 : n < 7.5 ? 5.0 : 10.0) * magnitude;
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0)
    ticks.push_back(k * step + 0.0);  // + 0.0 turns -0 into 0
  return ticks;
}

std::string tick_label(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

}  // namespace

SvgPlot::SvgPlot(std::pair<double, double> x_range, std::pair<double, double> y_range, std::string x_label,
                 std::string y_label, std::string title, double width_px, double height_px)
    : x_range_(x_range),
      y_range_(y_range),
      x_label_(std::move(x_label)),
      y_label_(std::move(y_label)),
      title_(std::move(title)),
      width_px_(width_px),
      height_px_(height_px) {
  auto valid_range = [](const std::pair<double, double>& r) {
    return std::isfinite(r.first) && std::isfinite(r.second) && r.second > r.first;
  };
  if (!valid_range(x_range_) || !valid_range(y_range_))
    throw std::invalid_argument("SvgPlot: axis ranges must be finite with max > min");
  const double top = kPlotMargin.top + (title_.empty() ? 0.0 : kPlotMargin.title);
  if (!(width_px_ > kPlotMargin.left + kPlotMargin.right + 20.0) ||
      !(height_px_ > top + kPlotMargin.bottom + 20.0))
    throw std::invalid_argument("SvgPlot: picture too small for its axes");
}

Vec2 SvgPlot::to_pixels(const Vec2& data) const {
  const double top = kPlotMargin.top + (title_.empty() ? 0.0 : kPlotMargin.title);
  const double plot_w = width_px_ - kPlotMargin.left - kPlotMargin.right;
  const double plot_h = height_px_ - top - kPlotMargin.bottom;
  return {kPlotMargin.left + (data.x() - x_range_.first) / (x_range_.second - x_range_.first) * plot_w,
          top + (y_range_.second - data.y()) / (y_range_.second - y_range_.first) * plot_h};
}

void SvgPlot::add_polyline(const std::vector<Vec2>& points, const SvgStyle& style, const std::string& label) {
  std::vector<Vec2> pixels;
  for (const Vec2& p : points) pixels.push_back(to_pixels(p));
  body_ += "<polyline" + points_attr(pixels) + style_attrs(style) + close_element("polyline", label);
  if (!label.empty()) legend_.emplace_back(label, style);
}

void SvgPlot::add_polygon(const std::vector<Vec2>& points, const SvgStyle& style, const std::string& label) {
  std::vector<Vec2> pixels;
  for (const Vec2& p : points) pixels.push_back(to_pixels(p));
  body_ += "<polygon" + points_attr(pixels) + style_attrs(style) + close_element("polygon", label);
  if (!label.empty()) legend_.emplace_back(label, style);
}

std::string SvgPlot::str() const {
  const Vec2 top_left = to_pixels({x_range_.first, y_range_.second});
  const Vec2 bottom_right = to_pixels({x_range_.second, y_range_.first});
  const double plot_w = bottom_right.x() - top_left.x(), plot_h = bottom_right.y() - top_left.y();

  std::string grid, ticks, labels;
  for (double x : nice_ticks(x_range_.first, x_range_.second)) {
    const double px = to_pixels({x, y_range_.first}).x();
    grid += "<line" + attr("x1", px) + attr("y1", top_left.y()) + attr("x2", px) +
            attr("y2", bottom_right.y()) + "/>\n";
    ticks += "<line" + attr("x1", px) + attr("y1", bottom_right.y()) + attr("x2", px) +
             attr("y2", bottom_right.y() + 5.0) + "/>\n";
    labels += text_element({px, bottom_right.y() + 8.0 + kTickFontPx}, tick_label(x), kTickFontPx, "black",
                           "middle");
  }
  for (double y : nice_ticks(y_range_.first, y_range_.second)) {
    const double py = to_pixels({x_range_.first, y}).y();
    grid += "<line" + attr("x1", top_left.x()) + attr("y1", py) + attr("x2", bottom_right.x()) +
            attr("y2", py) + "/>\n";
    ticks += "<line" + attr("x1", top_left.x() - 5.0) + attr("y1", py) + attr("x2", top_left.x()) +
             attr("y2", py) + "/>\n";
    labels += text_element({top_left.x() - 8.0, py + 0.35 * kTickFontPx}, tick_label(y), kTickFontPx, "black",
                           "end");
  }
  ticks += "<rect" + attr("x", top_left.x()) + attr("y", top_left.y()) + attr("width", plot_w) +
           attr("height", plot_h) + " fill=\"none\"/>\n";
  labels += text_element({top_left.x() + 0.5 * plot_w, height_px_ - 10.0}, x_label_, 14.0, "black", "middle");
  labels += "<text transform=\"translate(" + num(16.0) + "," + num(top_left.y() + 0.5 * plot_h) +
            ") rotate(-90)\" font-size=\"14\" fill=\"black\" text-anchor=\"middle\">" + escape_xml(y_label_) +
            "</text>\n";
  if (!title_.empty())
    labels += text_element({0.5 * width_px_, kPlotMargin.top + 0.5 * kPlotMargin.title}, title_, 16.0,
                           "black", "middle");

  std::string s = svg_open(width_px_, height_px_);
  s += clip_path_def("plot-area", top_left.x(), top_left.y(), plot_w, plot_h);
  s += "<g id=\"grid\" stroke=\"#e5e7eb\" stroke-width=\"1\">\n" + grid + "</g>\n";
  s += "<g id=\"data\" clip-path=\"url(#plot-area)\">\n" + body_ + "</g>\n";
  s += "<g id=\"axes\" stroke=\"black\" stroke-width=\"1\">\n" + ticks + "</g>\n";
  s += "<g id=\"axis-labels\">\n" + labels + "</g>\n";
  if (!legend_.empty()) {
    const double box_w = legend_text_width(legend_) + 16.0;
    const double box_h = static_cast<double>(legend_.size()) * kLegendRowPx + 8.0;
    const double x = bottom_right.x() - box_w - 8.0, y = top_left.y() + 8.0;
    s += "<g id=\"legend\">\n<rect" + attr("x", x) + attr("y", y) + attr("width", box_w) +
         attr("height", box_h) + " fill=\"white\" fill-opacity=\"0.85\" stroke=\"#9ca3af\"/>\n" +
         legend_rows(legend_, x + 8.0, y + 4.0 + 0.5 * kLegendRowPx) + "</g>\n";
  }
  return s + "</svg>\n";
}

void SvgPlot::write(const std::string& path) const { write_text_file(path, str()); }

}  // namespace amrrt
