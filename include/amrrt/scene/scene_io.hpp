#pragma once
/// @file
/// Loading and validating scenes. The file format (YAML; metres, seconds, radians) is specified,
/// field by field with a worked example, in docs/scene-format.md.
///
/// Every error is an amrrt::InputError naming the file, the field path (for example
/// `obstacles[2].radius`, `dynamic_obstacles[0].trajectory.points[1].t`) and the 1-based line.
/// Checked: YAML syntax, unknown and duplicate keys at every level, missing required fields,
/// wrong types (a quoted string is never a number), NaN and infinities, non-positive sizes,
/// polygons that are not simple, bounds with min >= max, a negative goal tolerance, start or goal
/// footprints leaving the bounds or touching a static obstacle (decided exactly on the shapes,
/// touching counts), waypoint times that do not increase, errors in referenced map files, values
/// outside the physical ranges of amrrt/scene/input_limits.hpp, and a `name` unusable as a file stem.
/// Parsing takes time linear in the text (yaml-cpp 0.7's multi-document loop, which can hang, is
/// not used).

#include <cstddef>
#include <optional>
#include <string>

#include "amrrt/scene/scene.hpp"
#include "amrrt/vehicle/vehicle_model.hpp"

namespace amrrt {

/// Reads and validates the scene file at `path`. Relative map paths inside it are resolved
/// against the file's directory. The scene's `source` is `path`; its `name` defaults to the
/// file's stem.
/// @throws InputError when the file cannot be read or is invalid.
Scene load_scene(const std::string& path);

/// Parses and validates scene YAML held in memory.
/// @param yaml_text the document.
/// @param source_name the name used in error messages and stored as Scene::source (its stem is
///        the default scene name).
/// @param base_dir directory against which relative `map.file` and `map.scenario.file` paths are
///        resolved ("" means the current directory).
/// @throws InputError when the document is invalid.
Scene parse_scene(const std::string& yaml_text, const std::string& source_name, const std::string& base_dir);

/// The scene file's optional `vehicle:` block (docs/scene-format.md); std::nullopt when absent.
/// load_scene and parse_scene check the block too, so a scene with a malformed one never loads.
/// @throws InputError naming the field (for example `vehicle.max_steering`) and its line, for an
///         unreadable or invalid file or block.
std::optional<VehicleConfig> load_vehicle(const std::string& path);
/// As load_vehicle, for YAML held in memory (`source_name` is used in messages).
std::optional<VehicleConfig> parse_vehicle(const std::string& yaml_text, const std::string& source_name);

/// Applies the semantic checks of the loader to a scene built in code: finite values within the
/// ranges of amrrt/scene/input_limits.hpp (coordinates, sizes, angles, times, speeds), simple
/// polygons, bounds min < max, goal tolerance >= 0, start and goal footprints inside the bounds and
/// clear of every static obstacle, valid dynamic obstacles. The name is not checked (nothing here
/// writes files: see safe_file_stem()).
/// @throws InputError with file "<scene>", the field path of the offending value, line 0.
void validate_scene(const Scene& scene);

/// Longest scene name usable as a file stem.
inline constexpr std::size_t kMaxFileStemLength = 100;

/// True when `name` can name a file inside an output folder on its own: 1-100 characters, each a
/// letter, digit, '_', '-' or '.', the first not '.' (so no separator, no "..", never absolute).
/// The loaders reject an explicit `name:` that is not.
bool is_safe_file_stem(const std::string& name);

/// `name` made safe as a file stem: every other character becomes '_', a name that is empty or
/// starts with '.' gets the prefix "scene", and it is cut to kMaxFileStemLength characters.
/// Every tool names its output files with this.
std::string safe_file_stem(const std::string& name);

}  // namespace amrrt
