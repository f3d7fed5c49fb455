#pragma once
/// @file
/// SVG pictures of scenes and planning results, and small 2-D plots.
///
/// SvgCanvas draws in the scene's world frame (metres, y up) and writes SVG pixels (y down).
/// Its drawing goes into named layers, emitted as `<g id="...">` groups in a fixed z-order
/// (scene, tree, reference, paths, labels), so that each stage can add its part in any
/// order and the picture still stacks the same way.
///
/// SvgPlot draws data with separate x and y scales (for example s-t and v-t diagrams):
/// axes, ticks, axis labels, polylines and filled polygons.
///
/// Numbers are written rounded to 0.01 px; text and attribute values are escaped for XML.
/// Every drawing call also @throws std::invalid_argument for a non-finite coordinate or size, or a
/// style out of its range (SvgStyle).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "amrrt/scene/scene.hpp"

namespace amrrt {

/// How an SVG element is painted. Colours are any SVG colour ("black", "#1f77b4", "none").
struct SvgStyle {
  std::string stroke = "black";  ///< outline colour, "none" for no outline
  double stroke_width_px = 1.0;  ///< outline width in pixels, >= 0
  std::string fill = "none";     ///< fill colour, "none" for no fill
  double opacity = 1.0;          ///< opacity of the whole element, in [0, 1]
  std::string dash;              ///< stroke-dasharray in pixels such as "6 4"; empty for solid

  /// An unfilled line style.
  static SvgStyle line(std::string colour, double width_px, std::string dash = "") {
    SvgStyle s;
    s.stroke = std::move(colour);
    s.stroke_width_px = width_px;
    s.dash = std::move(dash);
    return s;
  }
  /// A filled style, by default without outline.
  static SvgStyle filled(std::string fill_colour, double opacity = 1.0, std::string stroke_colour = "none",
                         double stroke_width_px = 1.0) {
    SvgStyle s;
    s.fill = std::move(fill_colour);
    s.opacity = opacity;
    s.stroke = std::move(stroke_colour);
    s.stroke_width_px = stroke_width_px;
    return s;
  }
};

/// The layers of an SvgCanvas, bottom to top.
enum class SvgLayer { Scene, Tree, Reference, Paths, Labels };

/// A picture of a region of the world frame.
///
/// The view rectangle maps to a `pixels_per_metre`-scaled area surrounded by `margin_px`;
/// the world point view.min lands at (margin, margin + view.height() * pixels_per_metre),
/// i.e. bottom-left. Everything but the labels layer is clipped to the view rectangle.
/// Legend entries are listed in a column to the right of the view, which widens the picture.
class SvgCanvas {
 public:
  /// @throws std::invalid_argument for an empty view, a non-positive scale or a negative margin.
  explicit SvgCanvas(const Bounds2& view, double pixels_per_metre = 100.0, double margin_px = 10.0);

  /// Pixel coordinates of a world point (metres).
  Vec2 to_pixels(const Vec2& world) const;
  /// Picture size in pixels, including margins and the legend column.
  double width_px() const;
  double height_px() const;

  /// Draws the scene into the scene layer: the map bounds, each static obstacle (one element
  /// each, class "obstacle", its name as tooltip), an occupancy grid layer (Scene::occupancy) as one
  /// path of occupied row runs (class "occupancy"; past 50,000 runs, runs of 2^k x 2^k-cell blocks
  /// filled when any of their cells is occupied, the block size in its tooltip), the robot footprint at start
  /// and goal with heading arrows, the goal tolerance circle, and each dynamic obstacle at `time_s` with its
  /// predicted trajectory over [time_s, time_s + horizon_s] dashed.
  /// @throws std::invalid_argument for a negative horizon.
  void draw_scene(const Scene& scene, double time_s = 0.0, double horizon_s = 10.0);

  /// Draws one shape (world frame) into a layer.
  void draw_shape(const Shape& shape, const SvgStyle& style, SvgLayer layer = SvgLayer::Paths,
                  const std::string& tooltip = "");

  /// Draws the edges of a search tree (world frame) into the tree layer as one path element.
  void draw_tree(const std::vector<std::pair<Vec2, Vec2>>& edges,
                 const SvgStyle& style = SvgStyle::line("#b4b4b4", 0.6));

  /// Draws a polyline through world points (nothing for an empty list). A non-empty label
  /// adds a legend entry with the same style.
  void draw_path(const std::vector<Vec2>& points, const SvgStyle& style, const std::string& label = "",
                 SvgLayer layer = SvgLayer::Paths);

  /// Draws a dot of `radius_px` pixels at each world point. @throws std::invalid_argument if radius_px <= 0.
  void draw_points(const std::vector<Vec2>& points, double radius_px, const SvgStyle& style,
                   SvgLayer layer = SvgLayer::Paths);

  /// Writes text with its baseline starting at a world point, into the labels layer.
  /// @throws std::invalid_argument if font_size_px <= 0.
  void draw_text(const Vec2& position, const std::string& text, double font_size_px = 14.0,
                 const std::string& colour = "black");

  /// Adds a legend entry: a short line sample in `style` and the label.
  void add_legend(const std::string& label, const SvgStyle& style);

  /// The complete SVG document.
  std::string str() const;
  /// Writes str() to a file. @throws std::runtime_error naming the file when it cannot be written.
  void write(const std::string& path) const;

 private:
  void append(SvgLayer layer, const std::string& element);
  std::string shape_element(const Shape& shape, const SvgStyle& style, const std::string& css_class,
                            const std::string& tooltip) const;
  double legend_width_px() const;

  Bounds2 view_;
  double pixels_per_metre_;
  double margin_px_;
  std::array<std::string, 5> layers_;
  std::vector<std::pair<std::string, SvgStyle>> legend_;
};

/// A 2-D plot with linear axes: data coordinates map to a plot area with separate x and y
/// scales; ticks at 1-2-5 steps, axis labels, an optional title and a legend.
class SvgPlot {
 public:
  /// `x_range` and `y_range` are (min, max) of the axes in data units.
  /// @throws std::invalid_argument for an empty range or a picture too small for its axes.
  SvgPlot(std::pair<double, double> x_range, std::pair<double, double> y_range, std::string x_label,
          std::string y_label, std::string title = "", double width_px = 640.0, double height_px = 420.0);

  /// Pixel coordinates of a data point.
  Vec2 to_pixels(const Vec2& data) const;

  /// Draws a polyline through data points; a non-empty label adds a legend entry.
  void add_polyline(const std::vector<Vec2>& points, const SvgStyle& style, const std::string& label = "");
  /// Draws a closed polygon through data points (filled per style); a non-empty label adds a legend entry.
  void add_polygon(const std::vector<Vec2>& points, const SvgStyle& style, const std::string& label = "");

  /// The complete SVG document.
  std::string str() const;
  /// Writes str() to a file. @throws std::runtime_error naming the file when it cannot be written.
  void write(const std::string& path) const;

 private:
  std::pair<double, double> x_range_, y_range_;
  std::string x_label_, y_label_, title_;
  double width_px_, height_px_;
  std::string body_;
  std::vector<std::pair<std::string, SvgStyle>> legend_;
};

}  // namespace amrrt
