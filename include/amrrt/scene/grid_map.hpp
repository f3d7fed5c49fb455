#pragma once
/// @file
/// Occupancy grids from the two common map formats, and their conversion into the static
/// obstacles of a scene.
///
/// - ROS map_server maps: a YAML file (`image`, `resolution`, `origin`, `occupied_thresh`,
///   `free_thresh`, `negate`, optional `mode`) naming a PGM (P2 or P5) or PNG image.
/// - MovingAI benchmark maps (`.map`, "type octile") and their scenario files (`.scen`).
///
/// Units: metres. Frame: the scene's world frame (x right, y up). Cell (i, j) of a grid covers
/// [origin.x + i * resolution, origin.x + (i + 1) * resolution] x
/// [origin.y + j * resolution, origin.y + (j + 1) * resolution]; row j = 0 is the bottom row.
/// Both file formats store the top row first; the loaders flip it.
///
/// Every loader throws amrrt::InputError naming the file, the field (for example
/// "resolution", "image", "row 37") and the 1-based line where known.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "amrrt/scene/geometry.hpp"

namespace amrrt {

/// How a loader resolves the cells a map marks unknown (as Nav2's `allow_unknown`):
/// Occupied (the default: a planner must not route through space no sensor has seen) or Free.
enum class UnknownCells { Occupied, Free };

/// Above this many merged boxes a scene keeps its map as a grid layer (Scene::occupancy)
/// instead of boxes: a checkerboard of 4096^2 cells would be 8.4 million boxes.
inline constexpr std::size_t kMaxMergedMapBoxes = std::size_t{1} << 16;

/// A binary occupancy grid: each cell is either free or occupied (unknown cells are already
/// resolved by the loaders, see load_ros_map(); `unknown` remembers which they were).
struct OccupancyGrid {
  int width = 0;               ///< cells along x, > 0
  int height = 0;              ///< cells along y, > 0
  double resolution = 1.0;     ///< metres per cell side, > 0
  Vec2 origin = Vec2::Zero();  ///< world position of the lower-left corner of cell (0, 0), metres
  std::vector<uint8_t>
      occupied;  ///< width * height flags (1 occupied, 0 free), row-major, row 0 at the bottom
  /// width * height flags (1: the map marks the cell unknown), same layout; empty when no cell is.
  std::vector<uint8_t> unknown;

  /// True when cell (x, y) is occupied. Precondition: 0 <= x < width, 0 <= y < height.
  bool is_occupied(int x, int y) const { return occupied[static_cast<size_t>(y) * width + x] != 0; }
  /// True when the map marks cell (x, y) unknown. Same precondition.
  bool is_unknown(int x, int y) const {
    return !unknown.empty() && unknown[static_cast<size_t>(y) * width + x] != 0;
  }
  /// The map's extent in the world frame: origin to origin + (width, height) * resolution.
  Bounds2 extent() const { return {origin, origin + Vec2(width * resolution, height * resolution)}; }
};

/// Loads a ROS map_server map from its YAML description.
///
/// Keys (all required except `mode`; any other key is rejected):
/// - `image`: path of a PGM (P2 or P5, maxval <= 65535) or PNG file, relative to the YAML file's
///   directory unless absolute. The format is detected from the file's first bytes.
/// - `resolution`: metres per pixel, finite, > 0.
/// - `origin`: [x, y, yaw], the world pose of the lower-left pixel's lower-left corner, metres
///   and radians. A non-zero yaw is rejected (a rotated grid cannot be described by axis-aligned
///   Bounds2).
/// - `occupied_thresh`, `free_thresh`: probabilities in [0, 1] with free_thresh <= occupied_thresh.
/// - `negate`: 0/1 or true/false.
/// - `mode`: trinary (default), scale or raw.
///
/// Pixel interpretation follows map_server: colour pixels are the integer average of their
/// colour channels (alpha excluded); samples with a maxval other than 255 are first scaled to
/// 0..255 with rounding. With v that 8-bit value (v replaced by 255 - v when negate is set),
/// p = (255 - v) / 255 and
/// - trinary: occupied if p > occupied_thresh, free if p < free_thresh, otherwise unknown;
/// - scale: as trinary, but a cell between the thresholds is known and below the lethal
///   threshold, so free, unless its pixel is not fully opaque: then it is unknown;
/// - raw: v is an occupancy in percent: occupied if v > 100 * occupied_thresh; v > 100
///   (conventionally 255) is unknown.
/// Unknown cells are occupied or free as `unknown` says (default occupied: a planner must not
/// route through space no sensor has seen); OccupancyGrid::unknown records them either way.
/// Image row 0 is the top of the map.
///
/// @throws InputError for an unreadable or malformed YAML or image file.
OccupancyGrid load_ros_map(const std::string& yaml_path, UnknownCells unknown = UnknownCells::Occupied);

/// Reads a PGM (P2 or P5) or PNG image and applies the map_server rules of load_ros_map() with
/// the given parameters. Exposed for tests and tools that have no YAML file.
/// `mode` is "trinary", "scale" or "raw".
/// @throws InputError naming `image_path` for an unreadable, truncated or malformed image, and
///         std::invalid_argument for invalid parameters (they come from code, not a file).
OccupancyGrid load_ros_map_image(const std::string& image_path, double resolution, const Vec2& origin,
                                 double occupied_thresh, double free_thresh, bool negate,
                                 const std::string& mode = "trinary",
                                 UnknownCells unknown = UnknownCells::Occupied);

/// Loads a MovingAI `.map` file: "type octile", "height H", "width W" (either order), "map",
/// then H rows of exactly W characters, the first row being the top of the map (y = H - 1).
/// '.', 'G' and 'S' (swamp) are passable; '@', 'O', 'T' (trees) and 'W' (water) are blocked —
/// water is passable only to water in the benchmark's own rules, which a ground robot cannot use.
/// Windows line ends are accepted; blank lines after the last row are ignored.
///
/// @param resolution metres per cell, finite and > 0.
/// @param origin world position of the map's lower-left corner, metres.
/// @throws InputError for an unreadable or malformed file (field "type", "height", "width",
///         "map" or "row N", N counting from 0 at the top row like .scen coordinates), and
///         std::invalid_argument for a bad resolution or origin.
OccupancyGrid load_movingai_map(const std::string& path, double resolution = 1.0,
                                const Vec2& origin = {0.0, 0.0});

/// One problem of a MovingAI scenario file.
struct MovingAiProblem {
  int bucket = 0;                  ///< difficulty bucket, >= 0
  std::string map;                 ///< map file as written in the .scen (usually a relative path)
  int map_width = 0;               ///< cells, > 0
  int map_height = 0;              ///< cells, > 0
  Vec2 start_cell = Vec2::Zero();  ///< (column, row) with row 0 the TOP row, as in the file
  Vec2 goal_cell = Vec2::Zero();   ///< (column, row) with row 0 the TOP row, as in the file
  double optimal_length = 0.0;     ///< octile optimal path length in cells, >= 0
};

/// Loads a MovingAI `.scen` file: a "version 1" (or "version 1.0") header, then one problem per
/// line with nine tab-separated fields: bucket, map, map width, map height, start x, start y,
/// goal x, goal y, optimal length. Blank lines are ignored; cells must lie inside the map size.
/// @throws InputError for an unreadable or malformed file, naming the line and the field ("version",
///         "bucket", "map", "map_width", "map_height", "start_x", "start_y", "goal_x", "goal_y",
///         "optimal_length"; none for a line with the wrong number of fields).
std::vector<MovingAiProblem> load_movingai_scenarios(const std::string& path);

/// World position of the centre of a MovingAI cell (column, row counted from the top) in a map of
/// `map_height` rows placed with the given resolution (metres per cell) and lower-left origin.
Vec2 movingai_cell_center(const Vec2& cell, int map_height, double resolution, const Vec2& origin);

/// Covers the occupied cells of a grid with disjoint axis-aligned boxes (heading 0): each box
/// takes the longest run of uncovered occupied cells along a row, starting at the lowest
/// leftmost uncovered cell, and grows upwards while the whole run stays occupied and uncovered.
/// The union of the boxes is exactly the union of the occupied cells; linear time in the cells.
/// Stops once it holds more than `max_boxes` boxes (the result then covers only part of the grid).
/// @throws std::invalid_argument when `occupied` does not hold width * height flags.
std::vector<OrientedBox> merge_occupied_cells(
    const OccupancyGrid& grid, std::size_t max_boxes = std::numeric_limits<std::size_t>::max());

}  // namespace amrrt
