// The geometry core's closed-form distances (src/geometry/planar_distance.hpp) against brute force:
// shapes sampled densely along their boundaries, with tolerances from the sample spacing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "geometry/planar_distance.hpp"

namespace amrrt::geometry {
namespace {

constexpr double kSpacing = 5e-3;  // boundary sample spacing, metres

// A random convex polygon: the hull of random points in a disk of `radius` about `centre`.
std::vector<Vec2> random_convex(std::mt19937_64& rng, const Vec2& centre, double radius) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec2> points;
  while (points.size() < 8) {
    const Vec2 p(u(rng), u(rng));
    if (p.norm() <= 1.0) points.push_back(centre + radius * p);
  }
  return convex_hull(points);
}

// Points along the closed polyline, at most kSpacing apart.
std::vector<Vec2> boundary_samples(const std::vector<Vec2>& v) {
  std::vector<Vec2> out;
  for (size_t i = 0; i < v.size(); ++i) {
    const Vec2 &a = v[i], &b = v[(i + 1) % v.size()];
    const int n = 1 + static_cast<int>((b - a).norm() / kSpacing);
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

std::vector<Vec2> circle_samples(const Circle& c) {
  std::vector<Vec2> out;
  const int n = 1 + static_cast<int>(2.0 * M_PI * c.radius / kSpacing);
  for (int k = 0; k < n; ++k) out.push_back(c.center + c.radius * heading_vector(2.0 * M_PI * k / n));
  return out;
}

double nearest(const Vec2& p, const std::vector<Vec2>& samples) {
  double d = std::numeric_limits<double>::infinity();
  for (const Vec2& q : samples) d = std::min(d, (p - q).norm());
  return d;
}

double nearest(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = std::numeric_limits<double>::infinity();
  for (const Vec2& p : a) d = std::min(d, nearest(p, b));
  return d;
}

// Penetration depth of two overlapping convex sets given by boundary samples: the least, over
// densely sampled directions u, of max_a(u . p) - min_b(u . q) (the support-function form).
double sampled_depth(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double depth = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4000; ++k) {
    const Vec2 u = heading_vector(2.0 * M_PI * k / 4000);
    double max_a = -std::numeric_limits<double>::infinity(), min_b = std::numeric_limits<double>::infinity();
    for (const Vec2& p : a) max_a = std::max(max_a, u.dot(p));
    for (const Vec2& q : b) min_b = std::min(min_b, u.dot(q));
    depth = std::min(depth, max_a - min_b);
  }
  return depth;
}

TEST(PlanarDistance, PointToConvexPolygonMatchesBoundarySamples) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int shape = 0; shape < 20; ++shape) {
    const std::vector<Vec2> poly = random_convex(rng, Vec2::Zero(), 1.5);
    const std::vector<Vec2> samples = boundary_samples(poly);
    for (int i = 0; i < 50; ++i) {
      const Vec2 p(u(rng), u(rng));
      const double d = convex_polygon_signed_distance(poly, p);
      EXPECT_NEAR(std::abs(d), nearest(p, samples), kSpacing) << shape << " " << i;
      if (std::abs(d) > kSpacing) {
        EXPECT_EQ(d < 0.0, polygon_contains(poly, p));
      }
    }
  }
}

TEST(PlanarDistance, SegmentToConvexPolygonMatchesSamples) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int shape = 0; shape < 10; ++shape) {
    const std::vector<Vec2> poly = random_convex(rng, Vec2::Zero(), 1.5);
    const std::vector<Vec2> samples = boundary_samples(poly);
    for (int i = 0; i < 10; ++i) {
      const Vec2 a(u(rng), u(rng)), b(u(rng), u(rng));
      const std::vector<Vec2> segment = boundary_samples({a, b});  // there and back: both ends
      bool inside = false;
      for (const Vec2& p : segment) inside = inside || polygon_contains(poly, p);
      const double reference = inside ? 0.0 : nearest(segment, samples);
      EXPECT_NEAR(segment_convex_polygon_distance(a, b, poly), reference, 2.0 * kSpacing)
          << shape << " " << i;
    }
  }
}

// Segment i of a test: its ends in [-3, 3]^2, a point (a = b) for every sixth, else short or long.
std::pair<Vec2, Vec2> random_segment(std::mt19937_64& rng, int i) {
  std::uniform_real_distribution<double> u(-3.0, 3.0), unit(0.0, 1.0);
  const Vec2 a(u(rng), u(rng));
  return {a, i % 6 == 0 ? a : a + (i % 2 ? 0.3 : 2.5) * unit(rng) * Vec2(u(rng), u(rng))};
}

// The distance from [a, b] to the polygon by dense samples (`samples`: the polygon's boundary): 0 when
// a sample of the segment lies inside.
double sampled_segment_distance(const Vec2& a, const Vec2& b, const std::vector<Vec2>& poly,
                                const std::vector<Vec2>& samples) {
  const std::vector<Vec2> segment = boundary_samples({a, b});
  for (const Vec2& p : segment)
    if (polygon_contains(poly, p)) return 0.0;
  return nearest(segment, samples);
}

// The collision world's shortcut for clear capsules: a separating line is claimed only for segments
// that are farther than the distance (by dense samples, and by the exact distance the world would
// otherwise compute), never within round-off of it, and for most segments well clear.
TEST(PlanarDistance, SegmentSeparatedOnlyWhenFartherThanTheDistance) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-3.0, 3.0), distance(0.02, 0.8);
  int separated = 0, well_clear = 0, well_clear_separated = 0;
  for (int shape = 0; shape < 20; ++shape) {
    const std::vector<Vec2> poly = random_convex(rng, Vec2(u(rng), u(rng)), 1.2);
    const EdgeLines lines = edge_lines(poly);
    const std::vector<Vec2> samples = boundary_samples(poly);
    for (int i = 0; i < 60; ++i) {
      const auto [a, b] = random_segment(rng, i);
      const double reference = sampled_segment_distance(a, b, poly, samples);
      const double exact = segment_convex_polygon_distance(a, b, poly);
      const double r = distance(rng);
      if (segment_separated(segment_probe(a, b, r), poly, lines)) {
        ++separated;
        EXPECT_GT(reference, r) << shape << " " << i;
        EXPECT_GT(exact, r) << shape << " " << i;
      }
      if (reference > r + 0.3) {
        ++well_clear;
        well_clear_separated += segment_separated(segment_probe(a, b, r), poly, lines);
      }
      // At the exact distance less round-off-sized gaps: never claimed.
      if (exact > 0.0) {
        for (const double gap : {0.0, 1e-12, 1e-10}) {
          EXPECT_FALSE(segment_separated(segment_probe(a, b, exact - gap), poly, lines))
              << shape << " " << i << " gap " << gap;
        }
      }
    }
  }
  EXPECT_GT(separated, 300);
  EXPECT_GT(well_clear_separated, 0.8 * well_clear) << well_clear_separated << " / " << well_clear;
}

// The collision world's exact capsule test: "farther than r" as the dense samples say, away from the
// threshold; and at every r, also within round-off of the distance, the answer of the full
// distance's comparison (itself checked against samples above), which the world's answers were.
TEST(PlanarDistance, SegmentFartherThanAgreesWithSamplesAndTheFullDistance) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0), distance(0.0, 0.8), unit(0.0, 1.0);
  int farther = 0, within = 0, meeting = 0;
  for (int shape = 0; shape < 20; ++shape) {
    const std::vector<Vec2> poly = random_convex(rng, Vec2(u(rng), u(rng)), 1.2);
    const std::vector<Vec2> samples = boundary_samples(poly);
    for (int i = 0; i < 90; ++i) {
      // Random segments, some through or inside the polygon; a third start off the middle of an edge
      // and move away or along it (nearest to the polygon there, not at a vertex).
      auto [a, b] = random_segment(rng, i);
      if (i >= 60) {
        const Vec2 &p = poly[i % poly.size()], &q = poly[(i + 1) % poly.size()];
        const Vec2 out = Vec2(q.y() - p.y(), p.x() - q.x()).normalized();
        a = 0.5 * (p + q) + 0.4 * unit(rng) * out;
        b = i % 3 == 0 ? a : a + (i % 2 ? out : 0.2 * (q - p)) * unit(rng);
      }
      const double reference = sampled_segment_distance(a, b, poly, samples);
      meeting += reference == 0.0;
      const double exact = segment_convex_polygon_distance(a, b, poly);
      const double r = distance(rng);
      if (reference > r + 2.0 * kSpacing) {
        ++farther;
        EXPECT_TRUE(segment_farther_than(a, b, poly, r)) << shape << " " << i;
      } else if (reference < r - 2.0 * kSpacing) {
        ++within;
        EXPECT_FALSE(segment_farther_than(a, b, poly, r)) << shape << " " << i;
      }
      for (const double d : {r, 0.0, exact, std::nextafter(exact, 0.0), std::nextafter(exact, 1.0)})
        EXPECT_EQ(segment_farther_than(a, b, poly, d), exact - d > 0.0) << shape << " " << i << " " << d;
    }
  }
  EXPECT_GT(farther, 300);
  EXPECT_GT(within, 120);
  EXPECT_GT(meeting, 60);
}

TEST(PlanarDistance, ConvexPolygonsDistanceAndDepthMatchSamples) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  int overlapping = 0, separated = 0;
  for (int i = 0; i < 60; ++i) {
    const std::vector<Vec2> a = random_convex(rng, Vec2::Zero(), 1.0);
    const std::vector<Vec2> b = random_convex(rng, Vec2(u(rng), u(rng)), 1.0);
    const std::vector<Vec2> sa = boundary_samples(a), sb = boundary_samples(b);
    const double d = convex_polygons_signed_distance(a, b);
    const double gap = nearest(sa, sb);
    bool meet = false;  // a boundary sample of one inside the other
    for (const Vec2& p : sa) meet = meet || polygon_contains(b, p);
    for (const Vec2& p : sb) meet = meet || polygon_contains(a, p);
    if (!meet && gap > 2.0 * kSpacing) {
      ++separated;
      EXPECT_NEAR(d, gap, 2.0 * kSpacing) << i;
      EXPECT_TRUE(convex_polygons_separated(a, b)) << i;
    } else if (meet) {
      const double depth = sampled_depth(sa, sb);
      if (depth < 2.0 * kSpacing) continue;  // grazing: the sampled sign is not reliable
      ++overlapping;
      // The directions are 1.6e-3 rad apart: support values are off by at most ~diameter * 1e-6.
      EXPECT_NEAR(-d, depth, 2.0 * kSpacing) << i;
      EXPECT_FALSE(convex_polygons_separated(a, b)) << i;
    }
  }
  EXPECT_GT(overlapping, 5);
  EXPECT_GT(separated, 5);
}

// Separated polygons: the distance equals the least over all vertex-edge pairs both ways (the
// function takes one square root of the least squared distance), also for rectangles side by side,
// end to end, turned and touching.
TEST(PlanarDistance, SeparatedPolygonsDistanceIsTheLeastOverAllVertexEdgePairs) {
  const auto all_pairs = [](const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
    double d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < a.size(); ++i)
      for (size_t j = 0; j < b.size(); ++j)
        d = std::min({d, point_segment_distance(a[i], b[j], b[(j + 1) % b.size()]),
                      point_segment_distance(b[j], a[i], a[(i + 1) % a.size()])});
    return d;
  };
  const auto rectangle = [](const Pose2& pose, double length, double width) {
    std::vector<Vec2> v;
    for (const Vec2& c : {Vec2(-0.5, -0.5), Vec2(0.5, -0.5), Vec2(0.5, 0.5), Vec2(-0.5, 0.5)})
      v.push_back(pose.to_world(Vec2(c.x() * length, c.y() * width)));
    return v;
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0), turn(-M_PI, M_PI), small(-1e-6, 1e-6);
  int checked = 0;
  for (int i = 0; i < 400; ++i) {
    std::vector<Vec2> a, b;
    if (i % 2 == 0) {
      a = random_convex(rng, Vec2::Zero(), 1.0);
      b = random_convex(rng, Vec2(u(rng), u(rng)), 1.0);
    } else {
      // A car and another one beside, ahead or at any heading; some exactly touching (gap 0).
      const double heading = i % 4 == 1 ? small(rng) : turn(rng);
      a = rectangle({0.0, 0.0, 0.0}, 4.4, 1.8);
      const double gap = i % 8 == 1 ? 0.0 : std::abs(u(rng)) / 4.0;
      const Vec2 at = i % 3 == 0 ? Vec2(u(rng), 1.8 + gap) : Vec2(4.4 + gap, u(rng) / 8.0);
      b = rectangle({at.x(), at.y(), heading}, 4.4, 1.8);
    }
    const double d = convex_polygons_signed_distance(a, b);
    if (d < 0.0) continue;  // overlapping: the depth, not a distance
    ++checked;
    EXPECT_NEAR(d, all_pairs(a, b), 1e-12) << i;
  }
  EXPECT_GT(checked, 150);
}

// Two rectangles: boxes_distance is the clamped polygon distance of their corners (side by side,
// end to end, crossed, overlapping, touching) and matches dense boundary samples.
TEST(PlanarDistance, BoxesDistanceMatchesThePolygonDistance) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-5.0, 5.0), turn(-M_PI, M_PI), size(0.3, 4.5);
  int separated = 0, overlapping = 0;
  for (int i = 0; i < 2000; ++i) {
    Box a, b;
    a.center = Vec2(u(rng), u(rng));
    b.center = i % 5 == 0 ? a.center + Vec2(0.0, 1.8) : Vec2(u(rng), u(rng));  // some touching
    const double ha = i % 5 == 0 ? 0.0 : turn(rng), hb = i % 5 == 0 ? 0.0 : turn(rng);
    a.axis = heading_vector(ha);
    b.axis = heading_vector(hb);
    a.half_length = i % 5 == 0 ? 2.2 : 0.5 * size(rng), a.half_width = i % 5 == 0 ? 0.9 : 0.5 * size(rng);
    b.half_length = i % 5 == 0 ? 2.2 : 0.5 * size(rng), b.half_width = i % 5 == 0 ? 0.9 : 0.5 * size(rng);
    const auto corners = [](const Box& box, double heading) {
      const auto c = OrientedBox{box.center, 2.0 * box.half_length, 2.0 * box.half_width, heading}.corners();
      return std::vector<Vec2>(c.begin(), c.end());
    };
    const std::vector<Vec2> pa = corners(a, ha), pb = corners(b, hb);
    const double polygon = std::max(0.0, convex_polygons_signed_distance(pa, pb));
    const double d = boxes_distance(a, b);
    EXPECT_NEAR(d, polygon, 1e-9) << i;
    (d > 0.0 ? separated : overlapping)++;
    if (d > 0.0 && i % 50 == 1) {
      EXPECT_NEAR(d, nearest(boundary_samples(pa), boundary_samples(pb)), 2.0 * kSpacing) << i;
    }
  }
  EXPECT_GT(separated, 500);
  EXPECT_GT(overlapping, 200);
}

TEST(PlanarDistance, ConvexPartsDisksAndPolygonsMatchSamples) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-2.5, 2.5), r(0.2, 1.0);
  for (int i = 0; i < 60; ++i) {
    const ConvexPart disk{Circle{Vec2(u(rng), u(rng)), r(rng)}, {}};
    const ConvexPart other = i % 2 ? ConvexPart{Circle{Vec2(u(rng), u(rng)), r(rng)}, {}}
                                   : ConvexPart{std::nullopt, random_convex(rng, Vec2::Zero(), 1.0)};
    const std::vector<Vec2> sa = circle_samples(*disk.circle);
    const std::vector<Vec2> sb =
        other.circle ? circle_samples(*other.circle) : boundary_samples(other.polygon);
    const double d = signed_distance(disk, other);
    EXPECT_DOUBLE_EQ(d, signed_distance(other, disk)) << i;
    // A disk's distance and depth are those of its centre less the radius: sampled directly.
    const double centre_distance = nearest(disk.circle->center, sb);
    const bool centre_inside =
        other.circle ? (disk.circle->center - other.circle->center).norm() < other.circle->radius
                     : polygon_contains(other.polygon, disk.circle->center);
    const double reference = (centre_inside ? -centre_distance : centre_distance) - disk.circle->radius;
    EXPECT_NEAR(d, reference, kSpacing) << i;
    if (reference > 2.0 * kSpacing) {
      EXPECT_NEAR(d, nearest(sa, sb), 2.0 * kSpacing) << i;
    }
  }
}

TEST(PlanarDistance, ShapeSignedDistanceOfEveryKindMatchesSamples) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-3.0, 3.0), jitter(-0.3, 0.3), spike(1.0, 2.0);
  for (int i = 0; i < 30; ++i) {
    std::vector<Vec2> star;  // non-convex, simple
    for (int k = 0; k < 14; ++k)
      star.push_back((k % 2 ? 0.5 : spike(rng)) * heading_vector(M_PI * (k + jitter(rng)) / 7.0));
    const OrientedBox box{Vec2(u(rng), u(rng)), 1.0 + std::abs(u(rng)), 0.5, u(rng)};
    const auto corners = box.corners();
    const Circle circle{Vec2(u(rng), u(rng)), 0.7};
    const std::vector<std::pair<Shape, std::vector<Vec2>>> cases = {
        {Polygon{star}, boundary_samples(star)},
        {box, boundary_samples({corners.begin(), corners.end()})},
        {circle, circle_samples(circle)}};
    for (const auto& [shape, samples] : cases) {
      const Vec2 p(u(rng), u(rng));
      const double d = shape_signed_distance(shape, p);
      EXPECT_NEAR(std::abs(d), nearest(p, samples), kSpacing) << i;
      if (std::abs(d) > kSpacing) {
        bool inside = false;
        if (const auto* c = std::get_if<Circle>(&shape)) {
          inside = (p - c->center).norm() < c->radius;
        } else {
          inside = polygon_contains(shape_vertices(shape), p);
        }
        EXPECT_EQ(d < 0.0, inside) << i;
      }
    }
  }
}

}  // namespace
}  // namespace amrrt::geometry
