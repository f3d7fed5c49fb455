#include "amrrt/scene/grid_map.hpp"

#include <png.h>

#include <charconv>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "amrrt/scene/input_error.hpp"
#include "yaml_fields.hpp"

namespace amrrt {
namespace {

// Larger images are refused before their pixels are allocated (a tiny compressed PNG can
// announce any size); 2^28 cells is a 16 km square at 1 cm per cell.
constexpr uint64_t kMaxCells = uint64_t{1} << 28;

// An image reduced to what map_server looks at: per pixel the 8-bit average of the colour
// channels and the 8-bit alpha. Row 0 is the top row.
struct MapImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> value;
  std::vector<uint8_t> alpha;  // 255 everywhere for images without an alpha channel
};

// ---- PGM (Netpbm P2 / P5) ---------------------------------------------------------------

class PgmReader {
 public:
  PgmReader(const std::string& path, const std::string& data) : path_(path), data_(data) {}

  MapImage read() {
    const bool ascii = data_.compare(0, 2, "P2") == 0;
    if (!ascii && data_.compare(0, 2, "P5") != 0) {
      fail("magic", 1, "unsupported Netpbm type '" + data_.substr(0, 2) + "' (expected P2 or P5 greyscale)");
    }
    pos_ = 2;
    if (pos_ >= data_.size() || !is_space(data_[pos_]))
      fail("magic", 1, "the magic number must be followed by whitespace");
    const uint64_t width = header_number("width", 1, std::numeric_limits<int>::max());
    const uint64_t height = header_number("height", 1, std::numeric_limits<int>::max());
    if (width * height > kMaxCells)
      fail("height", line_,
           "image too large: " + std::to_string(width) + " x " + std::to_string(height) + " pixels");
    const uint64_t maxval = header_number("maxval", 1, 65535);
    const uint64_t count = width * height;
    // Exactly one whitespace character separates the header from the pixels.
    if (pos_ >= data_.size()) fail("pixel data", line_, "truncated: no pixel data after the header");
    if (!is_space(data_[pos_])) fail("maxval", line_, "must be followed by whitespace");
    if (data_[pos_] == '\n') ++line_;
    ++pos_;

    MapImage image;
    image.width = static_cast<int>(width);
    image.height = static_cast<int>(height);
    if (ascii) {
      read_ascii_samples(image, count, maxval);
    } else {
      read_binary_samples(image, count, maxval);
    }
    image.alpha.assign(count, 255);
    return image;
  }

 private:
  [[noreturn]] void fail(const std::string& field, int line, const std::string& message) const {
    throw InputError(path_, field, line, "PGM: " + message);
  }
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  static bool is_digit(char c) { return c >= '0' && c <= '9'; }

  // Skips whitespace and '#' comments (which run to the end of their line).
  void skip_separators() {
    while (pos_ < data_.size()) {
      const char c = data_[pos_];
      if (c == '#') {
        while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
      } else if (is_space(c)) {
        if (c == '\n') ++line_;
        ++pos_;
      } else {
        break;
      }
    }
  }

  // Reads an unsigned decimal at the cursor. Returns false (cursor unchanged) when there is none.
  bool decimal(uint64_t limit, uint64_t* value, bool* overflow) {
    if (pos_ >= data_.size() || !is_digit(data_[pos_])) return false;
    uint64_t v = 0;
    *overflow = false;
    while (pos_ < data_.size() && is_digit(data_[pos_])) {
      v = v * 10 + static_cast<uint64_t>(data_[pos_] - '0');
      if (v > limit) *overflow = true;
      if (v > limit) v = limit + 1;  // keep it bounded; the overflow is reported below
      ++pos_;
    }
    *value = v;
    return true;
  }

  std::string token_at_cursor() const {
    size_t end = pos_;
    while (end < data_.size() && !is_space(data_[end]) && end - pos_ < 16) ++end;
    return data_.substr(pos_, end - pos_);
  }

  // A header field: a decimal in [min, max] followed by whitespace or a comment.
  uint64_t header_number(const std::string& field, uint64_t min, uint64_t max) {
    skip_separators();
    if (pos_ >= data_.size()) fail(field, line_, "truncated header: missing " + field);
    const std::string text = token_at_cursor();
    uint64_t value = 0;
    bool overflow = false;
    if (!decimal(max, &value, &overflow))
      fail(field, line_, "expected a decimal " + field + ", got '" + text + "'");
    if (pos_ < data_.size() && !is_space(data_[pos_]) && data_[pos_] != '#')
      fail(field, line_, "expected whitespace after " + field + ", got '" + text + "'");
    if (overflow || value < min)
      fail(field, line_,
           "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " + text);
    return value;
  }

  void read_ascii_samples(MapImage& image, uint64_t count, uint64_t maxval) {
    // Every sample but the last needs a digit and a separator: refuse impossible sizes before allocating.
    if (2 * count - 1 > data_.size() - pos_)
      fail("pixel data", line_,
           "truncated: the header announces " + std::to_string(count) + " samples but only " +
               std::to_string(data_.size() - pos_) + " bytes follow");
    image.value.resize(count);
    for (uint64_t i = 0; i < count; ++i) {
      skip_separators();
      if (pos_ >= data_.size())
        fail("pixel data", line_,
             "truncated: expected " + std::to_string(count) + " samples, found " + std::to_string(i));
      uint64_t sample = 0;
      bool overflow = false;
      if (!decimal(maxval, &sample, &overflow))
        fail("pixel data", line_, "expected a decimal sample, got '" + token_at_cursor() + "'");
      if (overflow)
        fail("pixel data", line_,
             sample_position(i, image.width) + " exceeds maxval " + std::to_string(maxval));
      image.value[i] = to_8bit(sample, maxval);
    }
    skip_separators();
    if (pos_ < data_.size())
      fail("pixel data", line_,
           "unexpected data after the " + std::to_string(count) + " samples (are width and height right?)");
  }

  void read_binary_samples(MapImage& image, uint64_t count, uint64_t maxval) {
    const uint64_t bytes_per_sample = maxval < 256 ? 1 : 2;
    const uint64_t available = data_.size() - pos_;
    if (available < count * bytes_per_sample)
      fail("pixel data", 0,
           "truncated: expected " + std::to_string(count * bytes_per_sample) +
               " bytes of pixel data, found " + std::to_string(available));
    if (available > count * bytes_per_sample)
      fail("pixel data", 0,
           std::to_string(available - count * bytes_per_sample) +
               " unexpected bytes after the pixel data (are width and height right?)");
    image.value.resize(count);
    const auto* bytes = reinterpret_cast<const unsigned char*>(data_.data()) + pos_;
    for (uint64_t i = 0; i < count; ++i) {
      // Two-byte samples are big-endian (Netpbm).
      const uint64_t sample =
          bytes_per_sample == 1 ? bytes[i] : (uint64_t{bytes[2 * i]} << 8) | bytes[2 * i + 1];
      if (sample > maxval)
        fail("pixel data", 0, sample_position(i, image.width) + " exceeds maxval " + std::to_string(maxval));
      image.value[i] = to_8bit(sample, maxval);
    }
  }

  static std::string sample_position(uint64_t index, int width) {
    return "sample at row " + std::to_string(index / width) + ", column " + std::to_string(index % width);
  }
  static uint8_t to_8bit(uint64_t sample, uint64_t maxval) {
    return static_cast<uint8_t>((sample * 255 + maxval / 2) / maxval);
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_ = 0;
  int line_ = 1;
};

// ---- PNG (libpng) --------------------------------------------------------------------------

struct PngDecoding {
  const std::string* data = nullptr;
  size_t read_pos = 0;
  uint32_t width = 0;
  uint32_t height = 0;
  int channels = 0;
  std::vector<uint8_t> pixels;
  std::vector<png_bytep> rows;
  char error[200] = {0};
};

void png_on_error(png_structp png, png_const_charp message) {
  auto* decoding = static_cast<PngDecoding*>(png_get_error_ptr(png));
  std::snprintf(decoding->error, sizeof(decoding->error), "%s", message);
  png_longjmp(png, 1);
}
void png_on_warning(png_structp, png_const_charp) {
}  // warnings (e.g. odd colour profiles) do not affect occupancy

void png_read_from_memory(png_structp png, png_bytep out, png_size_t length) {
  auto* decoding = static_cast<PngDecoding*>(png_get_io_ptr(png));
  if (decoding->data->size() - decoding->read_pos < length) png_error(png, "truncated PNG data");
  std::memcpy(out, decoding->data->data() + decoding->read_pos, length);
  decoding->read_pos += length;
}

struct PngReadGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngReadGuard() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

// libpng reports errors by longjmp: all state that changes after setjmp lives in *decoding (reached
// through a pointer, so never cached in registers) and no C++ object is constructed after setjmp.
bool decode_png(PngDecoding* decoding) {
  PngReadGuard guard;
  guard.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, decoding, png_on_error, png_on_warning);
  if (!guard.png) {
    std::snprintf(decoding->error, sizeof(decoding->error), "cannot create the PNG reader");
    return false;
  }
  guard.info = png_create_info_struct(guard.png);
  if (!guard.info) {
    std::snprintf(decoding->error, sizeof(decoding->error), "cannot create the PNG reader");
    return false;
  }
  if (setjmp(png_jmpbuf(guard.png))) return false;
  png_set_read_fn(guard.png, decoding, png_read_from_memory);
  png_read_info(guard.png, guard.info);
  decoding->width = png_get_image_width(guard.png, guard.info);
  decoding->height = png_get_image_height(guard.png, guard.info);
  if (uint64_t{decoding->width} * decoding->height > kMaxCells) png_error(guard.png, "image too large");
  png_set_expand(guard.png);    // palette -> RGB, 1/2/4-bit grey -> 8-bit, tRNS -> alpha
  png_set_scale_16(guard.png);  // 16-bit samples -> 8-bit, rounded
  png_read_update_info(guard.png, guard.info);
  decoding->channels = png_get_channels(guard.png, guard.info);
  const size_t row_bytes = png_get_rowbytes(guard.png, guard.info);
  if (row_bytes != size_t{decoding->width} * decoding->channels)
    png_error(guard.png, "unexpected row layout");
  decoding->pixels.resize(row_bytes * decoding->height);
  decoding->rows.resize(decoding->height);
  for (uint32_t r = 0; r < decoding->height; ++r) decoding->rows[r] = decoding->pixels.data() + r * row_bytes;
  png_read_image(guard.png, decoding->rows.data());
  png_read_end(guard.png, nullptr);
  return true;
}

MapImage read_png(const std::string& path, const std::string& data) {
  PngDecoding decoding;
  decoding.data = &data;
  if (!decode_png(&decoding)) throw InputError(path, "pixel data", 0, std::string("PNG: ") + decoding.error);
  MapImage image;
  image.width = static_cast<int>(decoding.width);
  image.height = static_cast<int>(decoding.height);
  const size_t count = size_t{decoding.width} * decoding.height;
  image.value.resize(count);
  image.alpha.resize(count);
  const int colour_channels = decoding.channels >= 3 ? 3 : 1;
  const bool has_alpha = decoding.channels == 2 || decoding.channels == 4;
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* px = decoding.pixels.data() + i * decoding.channels;
    int sum = 0;
    for (int c = 0; c < colour_channels; ++c) sum += px[c];
    image.value[i] = static_cast<uint8_t>(sum / colour_channels);  // integer average, as map_server
    image.alpha[i] = has_alpha ? px[colour_channels] : 255;
  }
  return image;
}

MapImage read_map_image(const std::string& path, const std::string& data) {
  static const char kPngSignature[] = "\x89PNG\r\n\x1a\n";
  if (data.compare(0, 8, std::string(kPngSignature, 8)) == 0) return read_png(path, data);
  if (!data.empty() && data[0] == 'P') return PgmReader(path, data).read();
  throw InputError(path, "magic", 1, "not a PGM (P2/P5) or PNG image (unrecognised first bytes)");
}

enum class RosMode { Trinary, Scale, Raw };

RosMode parse_mode(const std::string& mode) {
  if (mode == "trinary") return RosMode::Trinary;
  if (mode == "scale") return RosMode::Scale;
  if (mode == "raw") return RosMode::Raw;
  throw std::invalid_argument("unknown map mode '" + mode + "' (expected trinary, scale or raw)");
}

enum class RosCell { Free, Occupied, Unknown };

// map_server's rule for one pixel.
RosCell ros_cell(uint8_t value, uint8_t alpha, double occupied_thresh, double free_thresh, bool negate,
                 RosMode mode) {
  const int v = negate ? 255 - value : value;
  if (mode == RosMode::Raw) {
    if (v > 100) return RosCell::Unknown;
    return v > 100.0 * occupied_thresh ? RosCell::Occupied : RosCell::Free;
  }
  const double p = (255.0 - v) / 255.0;
  if (p > occupied_thresh) return RosCell::Occupied;
  if (p < free_thresh) return RosCell::Free;
  if (mode == RosMode::Trinary) return RosCell::Unknown;
  return alpha < 255 ? RosCell::Unknown : RosCell::Free;  // scale: unknown only when not opaque
}

OccupancyGrid grid_from_image(const MapImage& image, double resolution, const Vec2& origin,
                              double occupied_thresh, double free_thresh, bool negate, RosMode mode,
                              UnknownCells unknown) {
  OccupancyGrid grid;
  grid.width = image.width;
  grid.height = image.height;
  grid.resolution = resolution;
  grid.origin = origin;
  grid.occupied.resize(image.value.size());
  for (int r = 0; r < image.height; ++r) {
    const int y = image.height - 1 - r;  // image row 0 is the top of the map
    for (int x = 0; x < image.width; ++x) {
      const size_t src = static_cast<size_t>(r) * image.width + x;
      const size_t dst = static_cast<size_t>(y) * grid.width + x;
      const RosCell cell =
          ros_cell(image.value[src], image.alpha[src], occupied_thresh, free_thresh, negate, mode);
      if (cell == RosCell::Unknown) {
        if (grid.unknown.empty()) grid.unknown.assign(grid.occupied.size(), 0);
        grid.unknown[dst] = 1;
      }
      grid.occupied[dst] =
          cell == RosCell::Occupied || (cell == RosCell::Unknown && unknown == UnknownCells::Occupied) ? 1
                                                                                                       : 0;
    }
  }
  return grid;
}

void check_grid_placement(double resolution, const Vec2& origin) {
  if (!std::isfinite(resolution) || !(resolution > 0.0))
    throw std::invalid_argument("map resolution must be finite and > 0, got " + std::to_string(resolution));
  if (!origin.allFinite()) throw std::invalid_argument("map origin must be finite");
}

// ---- text helpers for the MovingAI formats -------------------------------------------------

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  return lines;
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

bool is_blank(const std::string& line) { return line.find_first_not_of(" \t\r\f\v") == std::string::npos; }

template <typename T>
bool parse_whole(const std::string& text, T* value) {
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, *value);
  return result.ec == std::errc() && result.ptr == end;
}

}  // namespace

OccupancyGrid load_ros_map_image(const std::string& image_path, double resolution, const Vec2& origin,
                                 double occupied_thresh, double free_thresh, bool negate,
                                 const std::string& mode, UnknownCells unknown) {
  check_grid_placement(resolution, origin);
  if (!(occupied_thresh >= 0.0 && occupied_thresh <= 1.0 && free_thresh >= 0.0 &&
        free_thresh <= occupied_thresh))
    throw std::invalid_argument("thresholds must satisfy 0 <= free_thresh <= occupied_thresh <= 1");
  const RosMode ros_mode = parse_mode(mode);
  const MapImage image = read_map_image(image_path, detail::read_file_or_throw(image_path));
  return grid_from_image(image, resolution, origin, occupied_thresh, free_thresh, negate, ros_mode, unknown);
}

OccupancyGrid load_ros_map(const std::string& yaml_path, UnknownCells unknown) {
  const detail::YamlReader reader(yaml_path);
  const detail::YNode root = reader.parse(detail::read_file_or_throw(yaml_path));
  if (root.node.IsNull()) reader.fail("", 1, "the map file is empty");
  reader.require_map(root,
                     {"image", "resolution", "origin", "occupied_thresh", "free_thresh", "negate", "mode"});

  const detail::YNode image_field = reader.required(root, "image");
  const std::string image = reader.nonempty_string(image_field);
  const double resolution = reader.positive(reader.required(root, "resolution"));
  const detail::YNode origin_field = reader.required(root, "origin");
  const std::vector<double> origin = reader.numbers(origin_field, 3);
  if (origin[2] != 0.0)
    reader.fail(origin_field,
                "a rotated map (yaw " + std::to_string(origin[2]) + " rad) is not supported: yaw must be 0");
  auto probability = [&](const char* key) {
    const detail::YNode field = reader.required(root, key);
    const double value = reader.number(field);
    if (value < 0.0 || value > 1.0) reader.fail(field, "must be in [0, 1], got " + field.node.Scalar());
    return value;
  };
  const double occupied_thresh = probability("occupied_thresh");
  const double free_thresh = probability("free_thresh");
  if (free_thresh > occupied_thresh)
    reader.fail(reader.required(root, "free_thresh"),
                "must be <= occupied_thresh (" + std::to_string(occupied_thresh) + ")");
  const bool negate = reader.boolean(reader.required(root, "negate"));
  std::string mode = "trinary";
  if (auto mode_field = reader.optional(root, "mode"))
    mode = reader.choice(*mode_field, {"trinary", "scale", "raw"});

  const std::string image_path =
      detail::resolve_path(std::filesystem::path(yaml_path).parent_path().string(), image);
  std::string data;
  if (auto error = detail::try_read_file(image_path, &data))
    reader.fail(image_field, "cannot read image file '" + image_path + "': " + *error);
  return grid_from_image(read_map_image(image_path, data), resolution, {origin[0], origin[1]},
                         occupied_thresh, free_thresh, negate, parse_mode(mode), unknown);
}

OccupancyGrid load_movingai_map(const std::string& path, double resolution, const Vec2& origin) {
  check_grid_placement(resolution, origin);
  const std::vector<std::string> lines = split_lines(detail::read_file_or_throw(path));
  auto fail = [&](const std::string& field, int line, const std::string& message) {
    throw InputError(path, field, line, message);
  };
  auto line_at = [&](size_t index) { return index < lines.size() ? lines[index] : std::string(); };

  const std::vector<std::string> type = split_words(line_at(0));
  if (type.size() != 2 || type[0] != "type") fail("type", 1, "expected 'type octile' on the first line");
  if (type[1] != "octile") fail("type", 1, "unsupported map type '" + type[1] + "' (expected octile)");

  int height = 0, width = 0;
  for (size_t index = 1; index <= 2; ++index) {
    const int line = static_cast<int>(index) + 1;
    const std::vector<std::string> words = split_words(line_at(index));
    if (words.size() != 2 || (words[0] != "height" && words[0] != "width"))
      fail("header", line, "expected 'height H' and 'width W' on lines 2 and 3");
    int& target = words[0] == "height" ? height : width;
    if (target != 0) fail(words[0], line, "given twice");
    if (!parse_whole(words[1], &target) || target <= 0)
      fail(words[0], line, "expected a positive integer, got '" + words[1] + "'");
  }
  if (split_words(line_at(3)) != std::vector<std::string>{"map"}) fail("map", 4, "expected 'map' on line 4");

  constexpr size_t kFirstRow = 4;
  if (lines.size() < kFirstRow + height)
    fail("map", static_cast<int>(lines.size()),
         "truncated: expected " + std::to_string(height) + " rows, found " +
             std::to_string(lines.size() - kFirstRow));
  for (int row = 0; row < height; ++row) {
    const std::string& text = lines[kFirstRow + row];
    const int line = static_cast<int>(kFirstRow) + row + 1;
    if (static_cast<int>(text.size()) != width)
      fail("row " + std::to_string(row), line,
           "has " + std::to_string(text.size()) + " characters, expected width " + std::to_string(width));
    const size_t bad = text.find_first_not_of(".GS@OTW");
    if (bad != std::string::npos)
      fail("row " + std::to_string(row), line,
           "column " + std::to_string(bad) + ": unknown terrain '" + text.substr(bad, 1) +
               "' (expected one of . G S @ O T W)");
  }
  for (size_t index = kFirstRow + height; index < lines.size(); ++index)
    if (!is_blank(lines[index]))
      fail("map", static_cast<int>(index) + 1,
           "unexpected content after the last of the " + std::to_string(height) + " rows");

  OccupancyGrid grid;
  grid.width = width;
  grid.height = height;
  grid.resolution = resolution;
  grid.origin = origin;
  grid.occupied.resize(static_cast<size_t>(width) * height);
  for (int row = 0; row < height; ++row) {
    const std::string& text = lines[kFirstRow + row];
    const int y = height - 1 - row;  // the first row of the file is the top of the map
    for (int x = 0; x < width; ++x) {
      const char c = text[x];
      grid.occupied[static_cast<size_t>(y) * width + x] = (c == '.' || c == 'G' || c == 'S') ? 0 : 1;
    }
  }
  return grid;
}

std::vector<MovingAiProblem> load_movingai_scenarios(const std::string& path) {
  const std::vector<std::string> lines = split_lines(detail::read_file_or_throw(path));
  auto fail = [&](const std::string& field, int line, const std::string& message) {
    throw InputError(path, field, line, message);
  };
  const std::vector<std::string> header = split_words(lines.empty() ? std::string() : lines[0]);
  if (header.size() != 2 || header[0] != "version")
    fail("version", 1, "expected 'version 1' on the first line");
  double version = 0.0;
  if (!parse_whole(header[1], &version) || version != 1.0)
    fail("version", 1, "unsupported version '" + header[1] + "' (expected 1)");

  static const char* const kFields[] = {"bucket",  "map",    "map_width", "map_height",    "start_x",
                                        "start_y", "goal_x", "goal_y",    "optimal_length"};
  std::vector<MovingAiProblem> problems;
  for (size_t index = 1; index < lines.size(); ++index) {
    if (is_blank(lines[index])) continue;
    const int line = static_cast<int>(index) + 1;
    std::vector<std::string> fields;
    for (size_t start = 0;;) {
      const size_t tab = lines[index].find('\t', start);
      fields.push_back(
          lines[index].substr(start, tab == std::string::npos ? std::string::npos : tab - start));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    if (fields.size() != 9)
      fail("", line, "expected 9 tab-separated fields, found " + std::to_string(fields.size()));
    auto integer = [&](int column, int min, int max_exclusive) {
      int value = 0;
      if (!parse_whole(fields[column], &value))
        fail(kFields[column], line, "expected an integer, got '" + fields[column] + "'");
      if (value < min || value >= max_exclusive)
        fail(kFields[column], line,
             "must be in [" + std::to_string(min) + ", " + std::to_string(max_exclusive) + "), got " +
                 fields[column]);
      return value;
    };
    constexpr int kIntMax = std::numeric_limits<int>::max();
    MovingAiProblem p;
    p.bucket = integer(0, 0, kIntMax);
    p.map = fields[1];
    if (p.map.empty()) fail(kFields[1], line, "must not be empty");
    p.map_width = integer(2, 1, kIntMax);
    p.map_height = integer(3, 1, kIntMax);
    p.start_cell = Vec2(integer(4, 0, p.map_width), integer(5, 0, p.map_height));
    p.goal_cell = Vec2(integer(6, 0, p.map_width), integer(7, 0, p.map_height));
    if (!parse_whole(fields[8], &p.optimal_length) || !std::isfinite(p.optimal_length))
      fail(kFields[8], line, "expected a finite number, got '" + fields[8] + "'");
    if (p.optimal_length < 0.0) fail(kFields[8], line, "must be >= 0, got " + fields[8]);
    problems.push_back(std::move(p));
  }
  return problems;
}

Vec2 movingai_cell_center(const Vec2& cell, int map_height, double resolution, const Vec2& origin) {
  return origin + resolution * Vec2(cell.x() + 0.5, (map_height - 1 - cell.y()) + 0.5);
}

std::vector<OrientedBox> merge_occupied_cells(const OccupancyGrid& grid, std::size_t max_boxes) {
  const int w = grid.width, h = grid.height;
  if (w < 0 || h < 0 || grid.occupied.size() != static_cast<size_t>(w) * h)
    throw std::invalid_argument("merge_occupied_cells: occupied must hold width * height flags");
  std::vector<uint8_t> covered(static_cast<size_t>(w) * h, 0);
  auto free_to_take = [&](int x, int y) {
    const size_t i = static_cast<size_t>(y) * w + x;
    return grid.occupied[i] != 0 && covered[i] == 0;
  };
  std::vector<OrientedBox> boxes;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!free_to_take(x, y)) continue;
      int run = 1;
      while (x + run < w && free_to_take(x + run, y)) ++run;
      int rows = 1;
      for (; y + rows < h; ++rows) {
        bool whole_run = true;
        for (int dx = 0; dx < run && whole_run; ++dx) whole_run = free_to_take(x + dx, y + rows);
        if (!whole_run) break;
      }
      for (int dy = 0; dy < rows; ++dy)
        std::fill_n(covered.begin() + static_cast<std::ptrdiff_t>(y + dy) * w + x, run, uint8_t{1});
      const double r = grid.resolution;
      boxes.push_back(
          OrientedBox{grid.origin + r * Vec2(x + 0.5 * run, y + 0.5 * rows), run * r, rows * r, 0.0});
      if (boxes.size() > max_boxes) return boxes;
      x += run - 1;
    }
  }
  return boxes;
}

}  // namespace amrrt
