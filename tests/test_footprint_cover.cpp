#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amrrt/scene/footprint_cover.hpp"

namespace amrrt {
namespace {

TEST(FootprintCover, CarGetsFourDisksOfTheDocumentedRadius) {
  const Footprint car = Footprint::rectangle(4.4, 1.8, {-0.2, 0.0});
  const std::vector<CoverDisk> cover = footprint_cover(car);
  ASSERT_EQ(cover.size(), 4u);
  for (const CoverDisk& d : cover) {
    EXPECT_NEAR(d.radius, std::hypot(4.4 / 8.0, 0.9), 1e-12);
    EXPECT_LE(d.radius, 1.2 * 0.9 + 1e-12);
    EXPECT_EQ(d.center.y(), 0.0);
  }
  EXPECT_NEAR(cover.front().center.x(), -0.2 - 2.2 + 0.55, 1e-12);  // rear first
  EXPECT_NEAR(cover.back().center.x(), -0.2 + 2.2 - 0.55, 1e-12);
  // Three disks would be larger than 1.2 w / 2.
  EXPECT_GT(footprint_cover(car, 3).front().radius, 1.2 * 0.9);
  EXPECT_EQ(footprint_cover(car, 7).size(), 7u);
}

TEST(FootprintCover, EveryPointOfTheRectangleIsInSomeDisk) {
  std::mt19937_64 rng(3);
  for (const Footprint& f : {Footprint::rectangle(4.4, 1.8, {-0.2, 0.0}), Footprint::rectangle(1.0, 3.0),
                             Footprint::rectangle(0.7, 0.5, {0.1, -0.05})}) {
    for (int n : {0, 1, 2, 5}) {
      const std::vector<CoverDisk> cover = footprint_cover(f, n);
      std::uniform_real_distribution<double> along(-0.5 * f.length, 0.5 * f.length),
          across(-0.5 * f.width, 0.5 * f.width);
      int uncovered = 0;
      // Random interior points and the four corners (the farthest points from the disks).
      std::vector<Vec2> points;
      for (int i = 0; i < 2000; ++i) points.push_back(f.center_offset + Vec2(along(rng), across(rng)));
      for (double sx : {-0.5, 0.5})
        for (double sy : {-0.5, 0.5}) points.push_back(f.center_offset + Vec2(sx * f.length, sy * f.width));
      for (const Vec2& p : points) {
        bool inside = false;
        for (const CoverDisk& d : cover) inside = inside || (p - d.center).norm() <= d.radius + 1e-12;
        uncovered += inside ? 0 : 1;
      }
      EXPECT_EQ(uncovered, 0) << "n " << n;
    }
  }
}

TEST(FootprintCover, AVeryLongThinRectangleGetsAtMostTheCapAndIsStillCovered) {
  // Sizes within the scene ranges ([1e-6, 1e5] m): the derived count was 1.5e11, past an int.
  for (const Footprint& f :
       {Footprint::rectangle(1e5, 1e-6), Footprint::rectangle(1000.0, 0.01, {3.0, 0.0})}) {
    const std::vector<CoverDisk> cover = footprint_cover(f);
    ASSERT_FALSE(cover.empty());
    EXPECT_LE(cover.size(), static_cast<std::size_t>(kMaxCoverDisks));
    int uncovered = 0;
    for (int i = 0; i <= 20000; ++i)
      for (const double sy : {-0.5, 0.0, 0.5}) {
        const Vec2 p = f.center_offset + Vec2((i / 20000.0 - 0.5) * f.length, sy * f.width);
        bool inside = false;
        for (const CoverDisk& d : cover) inside = inside || (p - d.center).norm() <= d.radius * (1.0 + 1e-12);
        uncovered += inside ? 0 : 1;
      }
    EXPECT_EQ(uncovered, 0) << f.length << " x " << f.width;
  }
}

TEST(FootprintCover, DiskIsItsOwnCoverAndBadInputThrows) {
  const std::vector<CoverDisk> cover = footprint_cover(Footprint::disk(0.3));
  ASSERT_EQ(cover.size(), 1u);
  EXPECT_EQ(cover[0].radius, 0.3);
  EXPECT_EQ(cover[0].center, Vec2::Zero());
  EXPECT_THROW(footprint_cover(Footprint::rectangle(1.0, 1.0), -1), std::invalid_argument);
  EXPECT_THROW(footprint_cover(Footprint::rectangle(0.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(footprint_cover(Footprint::disk(0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace amrrt
