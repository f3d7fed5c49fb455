// Occupancy grids: the ROS map_server format (PGM P2/P5, PNG), the MovingAI .map and .scen
// formats, and the merging of occupied cells into boxes. One test per malformed case.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "amrrt/scene/grid_map.hpp"
#include "amrrt/scene/input_error.hpp"

namespace amrrt {
namespace {

using ::testing::HasSubstr;

const std::string kData = AMRRT_TEST_DATA_DIR;

std::string data(const std::string& name) { return kData + "/" + name; }

// A fresh directory per test for malformed files written on the fly.
std::string temp_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "amrrt_grid_map" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string write_file(const std::string& dir, const std::string& name, const std::string& contents) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << contents;
  return path;
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The occupancy of every cell, rows from the top (as in the image) for readable expectations.
std::vector<std::string> rows_top_first(const OccupancyGrid& g) {
  std::vector<std::string> rows;
  for (int y = g.height - 1; y >= 0; --y) {
    std::string row;
    for (int x = 0; x < g.width; ++x) row += g.is_occupied(x, y) ? '#' : '.';
    rows.push_back(row);
  }
  return rows;
}

template <typename F>
InputError error_of(F&& load) {
  try {
    load();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("", "", 0, "");
}

void expect_error(const InputError& e, const std::string& file, const std::string& field, int line,
                  const std::string& message_part) {
  EXPECT_EQ(e.file(), file) << e.what();
  EXPECT_EQ(e.field(), field) << e.what();
  EXPECT_EQ(e.line(), line) << e.what();
  EXPECT_THAT(e.message(), HasSubstr(message_part)) << e.what();
  EXPECT_THAT(std::string(e.what()),
              HasSubstr(file + (line > 0 ? ":" + std::to_string(line) : std::string())));
}

// ---- ROS map_server: valid maps ----------------------------------------------------------------

// Pixels of the fixture (top row first): 0 254 254 254 / 254 205 89 90 / 254 254 254 0.
const std::vector<std::string> kTrinary = {"#...", ".###", "...#"};  // 205 and 90 unknown -> occupied
const std::vector<std::string> kScale = {"#...", "..#.", "...#"};    // between thresholds, opaque -> free

TEST(RosMap, LoadsYamlWithP5ImageResolutionOriginAndFlipsRows) {
  const OccupancyGrid g = load_ros_map(data("ros_map.yaml"));
  EXPECT_EQ(g.width, 4);
  EXPECT_EQ(g.height, 3);
  EXPECT_DOUBLE_EQ(g.resolution, 0.5);
  EXPECT_DOUBLE_EQ(g.origin.x(), -1.0);
  EXPECT_DOUBLE_EQ(g.origin.y(), 2.0);
  EXPECT_EQ(rows_top_first(g), kTrinary);
  EXPECT_TRUE(g.is_occupied(0, 2));   // top-left pixel is the cell at the top of the map
  EXPECT_FALSE(g.is_occupied(0, 0));  // bottom-left pixel is free
  const Bounds2 extent = g.extent();
  EXPECT_DOUBLE_EQ(extent.min.x(), -1.0);
  EXPECT_DOUBLE_EQ(extent.max.x(), 1.0);
  EXPECT_DOUBLE_EQ(extent.max.y(), 3.5);
}

TEST(RosMap, UnknownCellsAreOccupiedInTrinaryMode) {
  const OccupancyGrid g = load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, false, "trinary");
  EXPECT_TRUE(g.is_occupied(1, 1));  // 205: p = 0.19608, just above free_thresh
  EXPECT_TRUE(g.is_occupied(2, 1));  // 89: p = 0.6510 > 0.65
  EXPECT_TRUE(g.is_occupied(3, 1));  // 90: p = 0.6471, unknown
  EXPECT_EQ(rows_top_first(g), kTrinary);
}

TEST(RosMap, ThresholdsAreStrictComparisonsLikeMapServer) {
  // free_thresh equal to p(205) = 50/255 makes 205 not free (p < free_thresh fails): unknown.
  const OccupancyGrid unknown =
      load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 50.0 / 255.0, false);
  EXPECT_TRUE(unknown.is_occupied(1, 1));
  // Slightly above it, 205 is free; occupied_thresh at p(89) makes 89 not occupied (p > thresh fails).
  const OccupancyGrid freed =
      load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 166.0 / 255.0, 50.0 / 255.0 + 1e-9, false, "scale");
  EXPECT_FALSE(freed.is_occupied(1, 1));
  EXPECT_FALSE(freed.is_occupied(2, 1));
}

TEST(RosMap, ScaleModeTreatsOpaqueInBetweenCellsAsFree) {
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
            kScale);
}

TEST(RosMap, NegateInvertsTheGreyValues) {
  // Negated: 0 -> p 0 free; 254 -> p 0.996 occupied; 205 -> p 0.80 occupied; 89, 90 -> p 0.35 unknown.
  const OccupancyGrid g = load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, true);
  EXPECT_EQ(rows_top_first(g), (std::vector<std::string>{".###", "####", "###."}));
  const OccupancyGrid scaled =
      load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, true, "scale");
  EXPECT_EQ(rows_top_first(scaled), (std::vector<std::string>{".###", "##..", "###."}));
}

TEST(RosMap, RawModeReadsPercentOccupancy) {
  // 0 free; 254 and 205 > 100 are unknown -> occupied; 89 and 90 > 65 percent -> occupied.
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, false, "raw")),
            (std::vector<std::string>{".###", "####", "###."}));
  // With occupied_thresh 0.895, 89 (<= 89.5) is free and 90 is occupied.
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.895, 0.196, false, "raw")),
            (std::vector<std::string>{".###", "##.#", "###."}));
  // Negated: 0 -> 255 unknown; 254 -> 1 and 205 -> 50 free; 89 -> 166 and 90 -> 165 unknown.
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, true, "raw")),
            (std::vector<std::string>{"#...", "..##", "...#"}));
}

TEST(RosMap, AsciiP2MatchesBinaryP5) {
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_p2.pgm"), 1.0, {0, 0}, 0.65, 0.196, false)),
            kTrinary);
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_p2.pgm"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
            kScale);
}

TEST(RosMap, SixteenBitP5IsScaledTo8Bit) {
  EXPECT_EQ(
      rows_top_first(load_ros_map_image(data("map_p5_16bit.pgm"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
      kScale);
}

TEST(RosMap, SmallMaxvalP2IsScaledTo8Bit) {
  const std::string dir = temp_dir();
  // maxval 15: 15 -> 255 (free), 0 -> 0 (occupied), 12 -> 204 (p = 0.2: unknown), 5 -> 85 (p = 0.667:
  // occupied).
  const std::string path = write_file(dir, "m.pgm", "P2 4 1 15\n15 0 12 5\n");
  EXPECT_EQ(rows_top_first(load_ros_map_image(path, 1.0, {0, 0}, 0.65, 0.196, false)),
            (std::vector<std::string>{".###"}));
  EXPECT_EQ(rows_top_first(load_ros_map_image(path, 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
            (std::vector<std::string>{".#.#"}));
}

TEST(RosMap, GreyPngMatchesPgm) {
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_grey8.png"), 1.0, {0, 0}, 0.65, 0.196, false)),
            kTrinary);
  EXPECT_EQ(
      rows_top_first(load_ros_map_image(data("map_grey8.png"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
      kScale);
}

TEST(RosMap, SixteenBitPngIsScaledTo8Bit) {
  EXPECT_EQ(
      rows_top_first(load_ros_map_image(data("map_grey16.png"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
      kScale);
}

TEST(RosMap, RgbPngUsesTheIntegerAverageOfTheChannels) {
  // (89, 90, 90) averages to 89 by integer division (occupied); its exact mean 89.67 would be free.
  EXPECT_EQ(
      rows_top_first(load_ros_map_image(data("map_rgb8.png"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
      kScale);
}

TEST(RosMap, ScaleModeTreatsTranslucentInBetweenCellsAsUnknown) {
  // Top row: grey 150 opaque (free in scale mode), grey 150 alpha 128 (unknown -> occupied).
  // Bottom row: grey 0 and 254 fully transparent: decided by their grey value alone.
  EXPECT_EQ(rows_top_first(
                load_ros_map_image(data("map_grey_alpha8.png"), 1.0, {0, 0}, 0.65, 0.196, false, "scale")),
            (std::vector<std::string>{".#", "#."}));
  EXPECT_EQ(rows_top_first(load_ros_map_image(data("map_grey_alpha8.png"), 1.0, {0, 0}, 0.65, 0.196, false)),
            (std::vector<std::string>{"##", "#."}));
}

TEST(RosMap, ImagePathIsRelativeToTheYamlFile) {
  const std::string dir = temp_dir();
  std::filesystem::create_directories(dir + "/maps");
  std::filesystem::copy_file(data("map_grey8.png"), dir + "/maps/m.png");
  const std::string yaml =
      write_file(dir, "maps/m.yaml",
                 "image: m.png\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\n"
                 "free_thresh: 0.196\nnegate: false\nmode: scale\n");
  EXPECT_EQ(rows_top_first(load_ros_map(yaml)), kScale);
}

TEST(RosMap, InvalidParametersInCodeAreInvalidArgument) {
  EXPECT_THROW(load_ros_map_image(data("map_p5.pgm"), 0.0, {0, 0}, 0.65, 0.196, false),
               std::invalid_argument);
  EXPECT_THROW(load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.1, 0.196, false), std::invalid_argument);
  EXPECT_THROW(load_ros_map_image(data("map_p5.pgm"), 1.0, {0, 0}, 0.65, 0.196, false, "fancy"),
               std::invalid_argument);
}

// ---- ROS map_server: malformed YAML --------------------------------------------------------------

class RosYamlError : public ::testing::Test {
 protected:
  // A valid map YAML (lines 1-6) next to a copy of map_p5.pgm, with one line replaced or removed.
  InputError load_with(int line, const std::string& replacement) {
    dir_ = temp_dir();
    std::filesystem::copy_file(data("map_p5.pgm"), dir_ + "/map.pgm");
    std::vector<std::string> lines = {"image: map.pgm",          "resolution: 0.05",
                                      "origin: [1.0, 2.0, 0.0]", "occupied_thresh: 0.65",
                                      "free_thresh: 0.196",      "negate: 0"};
    std::string text;
    for (int i = 1; i <= static_cast<int>(lines.size()); ++i) {
      const std::string& l = i == line ? replacement : lines[i - 1];
      if (!l.empty()) text += l + "\n";
    }
    path_ = write_file(dir_, "map.yaml", text);
    return error_of([&] { load_ros_map(path_); });
  }
  std::string dir_, path_;
};

TEST_F(RosYamlError, MissingImage) {
  expect_error(load_with(1, ""), path_, "image", 1, "missing required field");
}
TEST_F(RosYamlError, ImageFileNotFound) {
  expect_error(load_with(1, "image: nowhere.pgm"), path_, "image", 1, "cannot read image file");
}
TEST_F(RosYamlError, ImageIsASequence) {
  expect_error(load_with(1, "image: [a]"), path_, "image", 1, "expected a string");
}
TEST_F(RosYamlError, ImageEmpty) {
  expect_error(load_with(1, "image: ''"), path_, "image", 1, "must not be empty");
}
TEST_F(RosYamlError, MissingResolution) {
  expect_error(load_with(2, ""), path_, "resolution", 1, "missing required field 'resolution'");
}
TEST_F(RosYamlError, ResolutionZero) {
  expect_error(load_with(2, "resolution: 0"), path_, "resolution", 2, "must be > 0");
}
TEST_F(RosYamlError, ResolutionNegative) {
  expect_error(load_with(2, "resolution: -0.05"), path_, "resolution", 2, "must be > 0");
}
TEST_F(RosYamlError, ResolutionNaN) {
  expect_error(load_with(2, "resolution: .nan"), path_, "resolution", 2, "finite");
}
TEST_F(RosYamlError, ResolutionInf) {
  expect_error(load_with(2, "resolution: .inf"), path_, "resolution", 2, "finite");
}
TEST_F(RosYamlError, ResolutionString) {
  expect_error(load_with(2, "resolution: fine"), path_, "resolution", 2, "expected a number");
}
TEST_F(RosYamlError, ResolutionQuoted) {
  expect_error(load_with(2, "resolution: \"0.05\""), path_, "resolution", 2, "quoted string");
}
TEST_F(RosYamlError, MissingOrigin) {
  expect_error(load_with(3, ""), path_, "origin", 1, "missing required field");
}
TEST_F(RosYamlError, OriginTwoElements) {
  expect_error(load_with(3, "origin: [1.0, 2.0]"), path_, "origin", 3, "sequence of 3 numbers");
}
TEST_F(RosYamlError, OriginNotASequence) {
  expect_error(load_with(3, "origin: 1.0"), path_, "origin", 3, "expected a sequence");
}
TEST_F(RosYamlError, OriginElementInf) {
  expect_error(load_with(3, "origin: [1.0, -.inf, 0.0]"), path_, "origin[1]", 3, "finite");
}
TEST_F(RosYamlError, OriginYawNonZero) {
  expect_error(load_with(3, "origin: [1.0, 2.0, 0.3]"), path_, "origin", 3, "yaw must be 0");
}
TEST_F(RosYamlError, MissingOccupiedThresh) {
  expect_error(load_with(4, ""), path_, "occupied_thresh", 1, "missing required field");
}
TEST_F(RosYamlError, OccupiedThreshAboveOne) {
  expect_error(load_with(4, "occupied_thresh: 1.2"), path_, "occupied_thresh", 4, "must be in [0, 1]");
}
TEST_F(RosYamlError, OccupiedThreshNaN) {
  expect_error(load_with(4, "occupied_thresh: .NaN"), path_, "occupied_thresh", 4, "finite");
}
TEST_F(RosYamlError, MissingFreeThresh) {
  expect_error(load_with(5, ""), path_, "free_thresh", 1, "missing required field");
}
TEST_F(RosYamlError, FreeThreshNegative) {
  expect_error(load_with(5, "free_thresh: -0.1"), path_, "free_thresh", 5, "must be in [0, 1]");
}
TEST_F(RosYamlError, FreeThreshAboveOccupiedThresh) {
  expect_error(load_with(5, "free_thresh: 0.7"), path_, "free_thresh", 5, "must be <= occupied_thresh");
}
TEST_F(RosYamlError, MissingNegate) {
  expect_error(load_with(6, ""), path_, "negate", 1, "missing required field");
}
TEST_F(RosYamlError, NegateNotABoolean) {
  expect_error(load_with(6, "negate: 2"), path_, "negate", 6, "expected a boolean");
}
TEST_F(RosYamlError, UnknownMode) {
  expect_error(load_with(6, "negate: 0\nmode: fancy"), path_, "mode", 7, "unknown value 'fancy'");
}
TEST_F(RosYamlError, UnknownKey) {
  expect_error(load_with(6, "negate: 0\nresolutoin: 0.1"), path_, "resolutoin", 7,
               "unknown key 'resolutoin'");
}
TEST_F(RosYamlError, DuplicateKey) {
  expect_error(load_with(6, "negate: 0\nresolution: 0.1"), path_, "resolution", 7,
               "duplicate key 'resolution'");
}
TEST_F(RosYamlError, InvalidYamlSyntax) {
  expect_error(load_with(3, "origin: [1.0, 2.0, 0.0"), path_, "", 4, "invalid YAML");
}
TEST_F(RosYamlError, SequenceItemAmongMappingKeys) {
  expect_error(load_with(1, "- image"), path_, "", 2, "a second YAML document starts here");
}

TEST(RosYamlFile, EmptyFile) {
  const std::string path = write_file(temp_dir(), "map.yaml", "");
  expect_error(error_of([&] { load_ros_map(path); }), path, "", 1, "empty");
}

TEST(RosYamlFile, NotAMapping) {
  const std::string path = write_file(temp_dir(), "map.yaml", "- image\n- resolution\n");
  expect_error(error_of([&] { load_ros_map(path); }), path, "", 1, "expected a mapping, got a sequence");
}

TEST(RosYamlFile, FileNotFound) {
  const std::string path = temp_dir() + "/absent.yaml";
  expect_error(error_of([&] { load_ros_map(path); }), path, "", 0, "cannot read file");
}

// ---- PGM: malformed images ------------------------------------------------------------------------

InputError pgm_error(const std::string& path) {
  return error_of([&] { load_ros_map_image(path, 1.0, {0, 0}, 0.65, 0.196, false); });
}

TEST(PgmError, BadMagicPpm) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P6 1 1 255\nabc");
  expect_error(pgm_error(p), p, "magic", 1, "unsupported Netpbm type 'P6'");
}
TEST(PgmError, NotAnImage) {
  const std::string p = write_file(temp_dir(), "m.pgm", "hello world\n");
  expect_error(pgm_error(p), p, "magic", 1, "not a PGM (P2/P5) or PNG image");
}
TEST(PgmError, EmptyFile) {
  const std::string p = write_file(temp_dir(), "m.pgm", "");
  expect_error(pgm_error(p), p, "magic", 1, "not a PGM");
}
TEST(PgmError, MagicNotFollowedByWhitespace) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5x 1 1 255\n\x01");
  expect_error(pgm_error(p), p, "magic", 1, "followed by whitespace");
}
TEST(PgmError, TruncatedHeaderMissingHeight) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n# only a width\n4");
  expect_error(pgm_error(p), p, "height", 3, "truncated header: missing height");
}
TEST(PgmError, WidthNotANumber) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P2\nfour 3\n255\n");
  expect_error(pgm_error(p), p, "width", 2, "expected a decimal width, got 'four'");
}
TEST(PgmError, WidthFollowedByGarbage) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P2\n4x 3\n255\n");
  expect_error(pgm_error(p), p, "width", 2, "expected whitespace after width");
}
TEST(PgmError, WidthZero) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n0 3\n255\n");
  expect_error(pgm_error(p), p, "width", 2, "must be in [1, 2147483647], got 0");
}
TEST(PgmError, HeightZero) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n4\n0\n255\n");
  expect_error(pgm_error(p), p, "height", 3, "must be in [1, 2147483647], got 0");
}
TEST(PgmError, WidthTooLarge) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n99999999999 3\n255\n");
  expect_error(pgm_error(p), p, "width", 2, "must be in [1, 2147483647], got 99999999999");
}
TEST(PgmError, ImageTooLarge) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n100000 100000\n255\n");
  expect_error(pgm_error(p), p, "height", 2, "image too large: 100000 x 100000 pixels");
}
TEST(PgmError, MaxvalZero) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n1 1\n0\n\x01");
  expect_error(pgm_error(p), p, "maxval", 3, "must be in [1, 65535], got 0");
}
TEST(PgmError, MaxvalTooLarge) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n1 1\n70000\n\x01");
  expect_error(pgm_error(p), p, "maxval", 3, "must be in [1, 65535], got 70000");
}
TEST(PgmError, NoPixelDataAfterHeader) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P5\n1 1\n255");
  expect_error(pgm_error(p), p, "pixel data", 3, "no pixel data");
}
TEST(PgmError, BinaryTruncated) {
  const std::string bytes = read_bytes(data("map_p5.pgm"));
  const std::string p = write_file(temp_dir(), "m.pgm", bytes.substr(0, bytes.size() - 3));
  expect_error(pgm_error(p), p, "pixel data", 0, "truncated: expected 12 bytes of pixel data, found 9");
}
TEST(PgmError, BinarySixteenBitTruncated) {
  const std::string bytes = read_bytes(data("map_p5_16bit.pgm"));
  const std::string p = write_file(temp_dir(), "m.pgm", bytes.substr(0, bytes.size() - 1));
  expect_error(pgm_error(p), p, "pixel data", 0, "expected 24 bytes of pixel data, found 23");
}
TEST(PgmError, BinaryTrailingBytes) {
  const std::string p = write_file(temp_dir(), "m.pgm", read_bytes(data("map_p5.pgm")) + "\n\n");
  expect_error(pgm_error(p), p, "pixel data", 0, "2 unexpected bytes after the pixel data");
}
TEST(PgmError, BinarySampleExceedsMaxval) {
  const std::string p = write_file(temp_dir(), "m.pgm", std::string("P5 2 1 100\n\x10\x65", 13));
  expect_error(pgm_error(p), p, "pixel data", 0, "sample at row 0, column 1 exceeds maxval 100");
}
TEST(PgmError, AsciiTruncated) {
  const std::string p =
      write_file(temp_dir(), "m.pgm", "P2\n4 3\n255\n0 254 254 254\n254 205 89 90\n254 254\n");
  expect_error(pgm_error(p), p, "pixel data", 7, "truncated: expected 12 samples, found 10");
}
TEST(PgmError, AsciiFarTooShortForItsHeader) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P2\n400 300\n255\n0 1 2\n");
  expect_error(pgm_error(p), p, "pixel data", 4, "announces 120000 samples but only 6 bytes follow");
}
TEST(PgmError, AsciiBadSample) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P2\n2 2\n255\n0 1\n2 x\n");
  expect_error(pgm_error(p), p, "pixel data", 5, "expected a decimal sample, got 'x'");
}
TEST(PgmError, AsciiSampleExceedsMaxval) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P2\n2 2\n15\n0 1\n16 3\n");
  expect_error(pgm_error(p), p, "pixel data", 5, "sample at row 1, column 0 exceeds maxval 15");
}
TEST(PgmError, AsciiTrailingSamples) {
  const std::string p = write_file(temp_dir(), "m.pgm", "P2\n2 1\n255\n0 1\n2\n");
  expect_error(pgm_error(p), p, "pixel data", 5, "unexpected data after the 2 samples");
}

TEST(Pgm, CommentsAndWhitespaceInTheHeaderAreSkipped) {
  const std::string p =
      write_file(temp_dir(), "m.pgm", "P2 # magic\n#\n  4\t# w\n\n 1 # h\n255\n0 254 0 254\n");
  EXPECT_EQ(rows_top_first(load_ros_map_image(p, 1.0, {0, 0}, 0.65, 0.196, false)),
            (std::vector<std::string>{"#.#."}));
}

// ---- PNG: malformed images ------------------------------------------------------------------------

TEST(PngError, Truncated) {
  const std::string bytes = read_bytes(data("map_grey8.png"));
  const std::string p = write_file(temp_dir(), "m.png", bytes.substr(0, 40));
  expect_error(pgm_error(p), p, "pixel data", 0, "PNG:");
}
TEST(PngError, TruncatedBeforeIend) {
  const std::string bytes = read_bytes(data("map_grey8.png"));
  const std::string p = write_file(temp_dir(), "m.png", bytes.substr(0, bytes.size() - 12));  // drop IEND
  expect_error(pgm_error(p), p, "pixel data", 0, "truncated PNG data");
}
TEST(PngError, CorruptChecksum) {
  std::string bytes = read_bytes(data("map_grey8.png"));
  bytes[20] = static_cast<char>(bytes[20] ^ 0x01);  // inside IHDR: its CRC no longer matches
  const std::string p = write_file(temp_dir(), "m.png", bytes);
  expect_error(pgm_error(p), p, "pixel data", 0, "PNG:");
}
TEST(PngError, SignatureOnly) {
  const std::string p = write_file(temp_dir(), "m.png", read_bytes(data("map_grey8.png")).substr(0, 8));
  expect_error(pgm_error(p), p, "pixel data", 0, "truncated PNG data");
}

// ---- MovingAI .map --------------------------------------------------------------------------------

TEST(MovingAiMap, LoadsAndFlipsRows) {
  const OccupancyGrid g = load_movingai_map(data("small.map"), 0.5, {1.0, 2.0});
  EXPECT_EQ(g.width, 6);
  EXPECT_EQ(g.height, 4);
  EXPECT_DOUBLE_EQ(g.resolution, 0.5);
  // '.', 'G', 'S' passable; '@', 'O', 'T', 'W' blocked.
  EXPECT_EQ(rows_top_first(g), (std::vector<std::string>{"##....", "##.#..", "....#.", ".....#"}));
  EXPECT_TRUE(g.is_occupied(0, 3));   // first file row is the top (y = H - 1)
  EXPECT_FALSE(g.is_occupied(0, 0));  // 'G'
  EXPECT_TRUE(g.is_occupied(5, 0));   // 'O'
  EXPECT_DOUBLE_EQ(g.extent().max.x(), 4.0);
  EXPECT_DOUBLE_EQ(g.extent().max.y(), 4.0);
}

TEST(MovingAiMap, AcceptsWindowsLineEndsWidthFirstAndTrailingBlankLines) {
  const std::string p =
      write_file(temp_dir(), "m.map", "type octile\r\nwidth 3\r\nheight 2\r\nmap\r\n.@.\r\nT.W\r\n\r\n\n");
  EXPECT_EQ(rows_top_first(load_movingai_map(p)), (std::vector<std::string>{".#.", "#.#"}));
}

TEST(MovingAiMap, InvalidPlacementIsInvalidArgument) {
  EXPECT_THROW(load_movingai_map(data("small.map"), -1.0), std::invalid_argument);
  EXPECT_THROW(load_movingai_map(data("small.map"), 1.0, {std::nan(""), 0.0}), std::invalid_argument);
}

InputError map_error(const std::string& contents, std::string* path) {
  *path = write_file(temp_dir(), "m.map", contents);
  return error_of([&] { load_movingai_map(*path); });
}

TEST(MovingAiMapError, FileNotFound) {
  const std::string p = temp_dir() + "/absent.map";
  expect_error(error_of([&] { load_movingai_map(p); }), p, "", 0, "cannot read file");
}
TEST(MovingAiMapError, EmptyFile) {
  std::string p;
  expect_error(map_error("", &p), p, "type", 1, "expected 'type octile'");
}
TEST(MovingAiMapError, MissingTypeLine) {
  std::string p;
  expect_error(map_error("height 1\nwidth 1\nmap\n.\n", &p), p, "type", 1, "expected 'type octile'");
}
TEST(MovingAiMapError, UnsupportedType) {
  std::string p;
  expect_error(map_error("type hex\nheight 1\nwidth 1\nmap\n.\n", &p), p, "type", 1,
               "unsupported map type 'hex'");
}
TEST(MovingAiMapError, MissingHeight) {
  std::string p;
  expect_error(map_error("type octile\nwidth 1\nmap\n.\n", &p), p, "header", 3,
               "expected 'height H' and 'width W'");
}
TEST(MovingAiMapError, HeightZero) {
  std::string p;
  expect_error(map_error("type octile\nheight 0\nwidth 1\nmap\n", &p), p, "height", 2, "positive integer");
}
TEST(MovingAiMapError, HeightNegative) {
  std::string p;
  expect_error(map_error("type octile\nheight -2\nwidth 1\nmap\n.\n", &p), p, "height", 2,
               "positive integer");
}
TEST(MovingAiMapError, WidthNotANumber) {
  std::string p;
  expect_error(map_error("type octile\nheight 1\nwidth 1.5\nmap\n.\n", &p), p, "width", 3,
               "positive integer, got '1.5'");
}
TEST(MovingAiMapError, WidthGivenTwice) {
  std::string p;
  expect_error(map_error("type octile\nwidth 1\nwidth 1\nmap\n.\n", &p), p, "width", 3, "given twice");
}
TEST(MovingAiMapError, MissingMapLine) {
  std::string p;
  expect_error(map_error("type octile\nheight 1\nwidth 1\n.\n", &p), p, "map", 4, "expected 'map'");
}
TEST(MovingAiMapError, TruncatedRows) {
  std::string p;
  expect_error(map_error("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", &p), p, "map", 6,
               "truncated: expected 3 rows, found 2");
}
TEST(MovingAiMapError, RowTooShort) {
  std::string p;
  expect_error(map_error("type octile\nheight 3\nwidth 4\nmap\n....\n...\n....\n", &p), p, "row 1", 6,
               "has 3 characters, expected width 4");
}
TEST(MovingAiMapError, RowTooLong) {
  std::string p;
  expect_error(map_error("type octile\nheight 2\nwidth 2\nmap\n..\n...\n", &p), p, "row 1", 6,
               "has 3 characters, expected width 2");
}
TEST(MovingAiMapError, UnknownTerrain) {
  std::string p;
  expect_error(map_error("type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n", &p), p, "row 1", 6,
               "column 1: unknown terrain 'x'");
}
TEST(MovingAiMapError, ContentAfterTheLastRow) {
  std::string p;
  expect_error(map_error("type octile\nheight 1\nwidth 2\nmap\n..\n\n..\n", &p), p, "map", 7,
               "unexpected content after the last of the 1 rows");
}

// ---- MovingAI .scen -------------------------------------------------------------------------------

TEST(MovingAiScen, LoadsProblems) {
  const std::vector<MovingAiProblem> problems = load_movingai_scenarios(data("small.map.scen"));
  ASSERT_EQ(problems.size(), 3u);
  EXPECT_EQ(problems[0].bucket, 0);
  EXPECT_EQ(problems[0].map, "small.map");
  EXPECT_EQ(problems[0].map_width, 6);
  EXPECT_EQ(problems[0].map_height, 4);
  EXPECT_EQ(problems[0].start_cell, Vec2(2, 0));
  EXPECT_EQ(problems[0].goal_cell, Vec2(4, 3));
  EXPECT_DOUBLE_EQ(problems[0].optimal_length, 4.41421356);
  EXPECT_EQ(problems[1].map, "maps/other/small.map");
  EXPECT_EQ(problems[2].bucket, 2);
}

TEST(MovingAiScen, CellCentreCountsRowsFromTheTop) {
  // Top-left cell of a 4-row map at 0.5 m per cell from origin (1, 2): centre (1.25, 3.75).
  const Vec2 c = movingai_cell_center({0, 0}, 4, 0.5, {1.0, 2.0});
  EXPECT_NEAR(c.x(), 1.25, 1e-12);
  EXPECT_NEAR(c.y(), 3.75, 1e-12);
  const Vec2 d = movingai_cell_center({5, 3}, 4, 1.0, {0.0, 0.0});
  EXPECT_NEAR(d.x(), 5.5, 1e-12);
  EXPECT_NEAR(d.y(), 0.5, 1e-12);
}

TEST(MovingAiScen, AcceptsVersionOnePointZeroAndBlankLines) {
  const std::string p =
      write_file(temp_dir(), "s.scen", "version 1.0\n\n1\tm.map\t3\t2\t0\t0\t2\t1\t2.5\r\n\n");
  const auto problems = load_movingai_scenarios(p);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_DOUBLE_EQ(problems[0].optimal_length, 2.5);
}

InputError scen_error(const std::string& contents, std::string* path) {
  *path = write_file(temp_dir(), "s.scen", contents);
  return error_of([&] { load_movingai_scenarios(*path); });
}

TEST(MovingAiScenError, FileNotFound) {
  const std::string p = temp_dir() + "/absent.scen";
  expect_error(error_of([&] { load_movingai_scenarios(p); }), p, "", 0, "cannot read file");
}
TEST(MovingAiScenError, MissingVersion) {
  std::string p;
  expect_error(scen_error("0\tm.map\t3\t2\t0\t0\t2\t1\t2.5\n", &p), p, "version", 1, "expected 'version 1'");
}
TEST(MovingAiScenError, UnsupportedVersion) {
  std::string p;
  expect_error(scen_error("version 2\n", &p), p, "version", 1, "unsupported version '2'");
}
TEST(MovingAiScenError, TooFewFields) {
  std::string p;
  expect_error(scen_error("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\n", &p), p, "", 2,
               "expected 9 tab-separated fields, found 8");
}
TEST(MovingAiScenError, SpacesInsteadOfTabs) {
  std::string p;
  expect_error(scen_error("version 1\n0 m.map 3 2 0 0 2 1 2.5\n", &p), p, "", 2, "found 1");
}
TEST(MovingAiScenError, BucketNotAnInteger) {
  std::string p;
  expect_error(scen_error("version 1\nx\tm.map\t3\t2\t0\t0\t2\t1\t2.5\n", &p), p, "bucket", 2,
               "expected an integer");
}
TEST(MovingAiScenError, BucketNegative) {
  std::string p;
  expect_error(scen_error("version 1\n-1\tm.map\t3\t2\t0\t0\t2\t1\t2.5\n", &p), p, "bucket", 2,
               "must be in [0,");
}
TEST(MovingAiScenError, EmptyMapName) {
  std::string p;
  expect_error(scen_error("version 1\n0\t\t3\t2\t0\t0\t2\t1\t2.5\n", &p), p, "map", 2, "must not be empty");
}
TEST(MovingAiScenError, MapWidthZero) {
  std::string p;
  expect_error(scen_error("version 1\n0\tm.map\t0\t2\t0\t0\t2\t1\t2.5\n", &p), p, "map_width", 2,
               "must be in [1,");
}
TEST(MovingAiScenError, StartXOutsideTheMap) {
  std::string p;
  expect_error(
      scen_error("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t2.5\n0\tm.map\t3\t2\t3\t0\t2\t1\t2.5\n", &p), p,
      "start_x", 3, "must be in [0, 3), got 3");
}
TEST(MovingAiScenError, GoalYOutsideTheMap) {
  std::string p;
  expect_error(scen_error("version 1\n0\tm.map\t3\t2\t0\t0\t2\t2\t2.5\n", &p), p, "goal_y", 2,
               "must be in [0, 2)");
}
TEST(MovingAiScenError, OptimalLengthNegative) {
  std::string p;
  expect_error(scen_error("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\t-2.5\n", &p), p, "optimal_length", 2,
               "must be >= 0");
}
TEST(MovingAiScenError, OptimalLengthNaN) {
  std::string p;
  expect_error(scen_error("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\tnan\n", &p), p, "optimal_length", 2,
               "expected a finite number");
}
TEST(MovingAiScenError, OptimalLengthNotANumber) {
  std::string p;
  expect_error(scen_error("version 1\n0\tm.map\t3\t2\t0\t0\t2\t1\tfar\n", &p), p, "optimal_length", 2,
               "expected a finite number, got 'far'");
}

// ---- merging occupied cells -----------------------------------------------------------------------

// Counts, for every cell, how many boxes cover its centre, and checks every box is cell-aligned.
std::vector<int> coverage(const OccupancyGrid& g, const std::vector<OrientedBox>& boxes) {
  std::vector<int> count(static_cast<size_t>(g.width) * g.height, 0);
  for (const OrientedBox& b : boxes) {
    EXPECT_EQ(b.heading, 0.0);
    const double x0 = (b.center.x() - 0.5 * b.length - g.origin.x()) / g.resolution;
    const double y0 = (b.center.y() - 0.5 * b.width - g.origin.y()) / g.resolution;
    const double nx = b.length / g.resolution, ny = b.width / g.resolution;
    const int ix = static_cast<int>(std::lround(x0)), iy = static_cast<int>(std::lround(y0));
    const int jx = static_cast<int>(std::lround(nx)), jy = static_cast<int>(std::lround(ny));
    EXPECT_NEAR(x0, ix, 1e-9);
    EXPECT_NEAR(y0, iy, 1e-9);
    EXPECT_NEAR(nx, jx, 1e-9);
    EXPECT_NEAR(ny, jy, 1e-9);
    EXPECT_GE(jx, 1);
    EXPECT_GE(jy, 1);
    EXPECT_GE(ix, 0);
    EXPECT_GE(iy, 0);
    EXPECT_LE(ix + jx, g.width);
    EXPECT_LE(iy + jy, g.height);
    for (int y = std::max(iy, 0); y < std::min(iy + jy, g.height); ++y)
      for (int x = std::max(ix, 0); x < std::min(ix + jx, g.width); ++x)
        ++count[static_cast<size_t>(y) * g.width + x];
  }
  return count;
}

TEST(MergeOccupiedCells, SmallMapGivesTheGreedyBoxes) {
  const OccupancyGrid g = load_movingai_map(data("small.map"), 0.5, {1.0, 2.0});
  const std::vector<OrientedBox> boxes = merge_occupied_cells(g);
  // Bottom-up: (5,0); (4,1); the 2 x 2 block at (0,2); (3,2).
  ASSERT_EQ(boxes.size(), 4u);
  EXPECT_NEAR(boxes[0].center.x(), 1.0 + 0.5 * 5.5, 1e-12);
  EXPECT_NEAR(boxes[0].center.y(), 2.0 + 0.5 * 0.5, 1e-12);
  EXPECT_NEAR(boxes[2].center.x(), 1.0 + 0.5 * 1.0, 1e-12);
  EXPECT_NEAR(boxes[2].center.y(), 2.0 + 0.5 * 3.0, 1e-12);
  EXPECT_NEAR(boxes[2].length, 1.0, 1e-12);
  EXPECT_NEAR(boxes[2].width, 1.0, 1e-12);
  const std::vector<int> count = coverage(g, boxes);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      EXPECT_EQ(count[static_cast<size_t>(y) * g.width + x], g.is_occupied(x, y) ? 1 : 0);
}

TEST(MergeOccupiedCells, FullAndEmptyGrids) {
  OccupancyGrid g;
  g.width = 7;
  g.height = 5;
  g.resolution = 0.25;
  g.origin = {-1.0, 3.0};
  g.occupied.assign(35, 0);
  EXPECT_TRUE(merge_occupied_cells(g).empty());
  g.occupied.assign(35, 1);
  const std::vector<OrientedBox> boxes = merge_occupied_cells(g);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_NEAR(boxes[0].length, 1.75, 1e-12);
  EXPECT_NEAR(boxes[0].width, 1.25, 1e-12);
  EXPECT_NEAR(boxes[0].center.x(), -1.0 + 0.875, 1e-12);
  EXPECT_NEAR(boxes[0].center.y(), 3.0 + 0.625, 1e-12);
}

TEST(MergeOccupiedCells, RejectsInconsistentGrid) {
  OccupancyGrid g;
  g.width = 3;
  g.height = 2;
  g.occupied.assign(5, 1);
  EXPECT_THROW(merge_occupied_cells(g), std::invalid_argument);
}

TEST(MergeOccupiedCells, RandomThousandByThousandGridIsCoveredExactlyOnce) {
  std::mt19937_64 rng(20240611);
  OccupancyGrid g;
  g.width = 1000;
  g.height = 1000;
  g.resolution = 0.05;
  g.origin = {-3.0, 7.0};
  g.occupied.resize(1000 * 1000);
  // Mixed texture: random blobs (rectangles) over sparse noise, so boxes of many shapes appear.
  std::bernoulli_distribution noise(0.15);
  for (auto& c : g.occupied) c = noise(rng) ? 1 : 0;
  std::uniform_int_distribution<int> pos(0, 999), size(1, 60);
  for (int k = 0; k < 300; ++k) {
    const int x0 = pos(rng), y0 = pos(rng), w = size(rng), h = size(rng);
    for (int y = y0; y < std::min(1000, y0 + h); ++y)
      for (int x = x0; x < std::min(1000, x0 + w); ++x) g.occupied[static_cast<size_t>(y) * 1000 + x] = 1;
  }
  const std::vector<OrientedBox> boxes = merge_occupied_cells(g);
  const std::vector<int> count = coverage(g, boxes);
  size_t occupied = 0, wrong = 0;
  for (size_t i = 0; i < count.size(); ++i) {
    occupied += g.occupied[i];
    wrong += count[i] != (g.occupied[i] ? 1 : 0);
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_LT(boxes.size(), occupied);  // merging actually merged
}

}  // namespace
}  // namespace amrrt
