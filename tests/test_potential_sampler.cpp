#include <gtest/gtest.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/PathLengthDirectInfSampler.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "amrrt/path_planning/potential_sampler.hpp"
#include "planner_test_scenes.hpp"

namespace amrrt {
namespace {

namespace ob = ompl::base;
using Mode = PotentialParams::VoronoiMode;

// The statistical tests below draw from OMPL's generators: seeded before any exists, so each run
// (ctest runs every test in its own process) gives the same samples.
const bool kOmplSeeded = [] {
  ompl::RNG::setSeed(20261221);
  return true;
}();

std::shared_ptr<PotentialInformedSampler> make_sampler(const test::Problem& p,
                                                       const PotentialParams& params) {
  const double min_clearance = p.world->robot().bounding_radius() + params.clearance_margin;
  auto graph = std::make_shared<const VoronoiGraph>(voronoi_graph(*p.world, min_clearance));
  p.pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(p.si));
  return std::make_shared<PotentialInformedSampler>(p.pdef, 100, graph, params);
}

// A sampler of `mode` with the given gains whose wrapped sampler (start, goal) is built.
std::shared_ptr<PotentialInformedSampler> ready_sampler(const test::Problem& p, Mode mode, double k_goal,
                                                        double k_vor) {
  PotentialParams params;
  params.mode = mode;
  params.k_goal = k_goal;
  params.k_vor = k_vor;
  auto sampler = make_sampler(p, params);
  ob::ScopedState<> s(p.si);
  sampler->sampleUniform(s.get(), ob::Cost(std::numeric_limits<double>::infinity()));
  return sampler;
}

void expect_gradient_matches_finite_differences(Mode mode, double max_cost) {
  const test::Problem p = test::make_problem(test::simple_scene());
  PotentialParams params;
  params.mode = mode;
  params.k_goal = 0.7;
  params.k_vor = 1.3;
  auto sampler = make_sampler(p, params);
  ob::ScopedState<> s(p.si);
  sampler->sampleUniform(s.get(), ob::Cost(max_cost));  // builds the wrapped sampler (start, goal)
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coord(0.5, 15.5);
  const double h = 1e-6;
  for (int i = 0; i < 200; ++i) {
    const Vec2 x(coord(rng), coord(rng));
    const Vec2 g = sampler->potential_gradient(x, max_cost);
    const Vec2 fd(
        (sampler->potential(x + Vec2(h, 0), max_cost) - sampler->potential(x - Vec2(h, 0), max_cost)) /
            (2 * h),
        (sampler->potential(x + Vec2(0, h), max_cost) - sampler->potential(x - Vec2(0, h), max_cost)) /
            (2 * h));
    EXPECT_NEAR((g - fd).norm(), 0.0, 1e-4 * std::max(1.0, g.norm())) << "x = " << x.transpose();
  }
}

TEST(PotentialInformedSampler, LiteralGradientMatchesFiniteDifferences) {
  expect_gradient_matches_finite_differences(Mode::Literal, std::numeric_limits<double>::infinity());
}

TEST(PotentialInformedSampler, LocalGradientMatchesFiniteDifferences) {
  // The nearest Voronoi point changes only on a measure-zero set, which 200 points miss.
  expect_gradient_matches_finite_differences(Mode::Local, 25.0);
}

// Local mode's U_vor against a brute-force scan of the graph: the nearest point of the vertices inside
// the ellipse and the segments with an end inside it, while the informed set shrinks and grows again,
// at points along short walks (many queries per cell of the sampler's index) and scattered ones.
TEST(PotentialInformedSampler, LocalPotentialUsesTheNearestEligiblePoint) {
  const test::Problem p = test::make_problem(test::simple_scene());
  auto sampler = ready_sampler(p, Mode::Local, 0.7, 1.3);
  const PotentialParams& params = sampler->params();
  const VoronoiGraph graph =
      voronoi_graph(*p.world, p.world->robot().bounding_radius() + params.clearance_margin);
  ASSERT_GT(graph.segments.size(), 10u);
  const Vec2 goal = p.scene.goal.position();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coord(-1.0, 17.0), step(-0.05, 0.05);
  const double kInf = std::numeric_limits<double>::infinity();
  for (const double max_cost : {kInf, 30.0, 24.0, 21.0, 20.0, 24.0, kInf}) {
    const auto inside = [&](const Vec2& v) {
      return !std::isfinite(max_cost) || sampler->ellipse_cost(v) < max_cost;
    };
    Vec2 x(coord(rng), coord(rng));
    for (int i = 0; i < 1500; ++i) {
      x = i % 30 == 0 ? Vec2(coord(rng), coord(rng)) : Vec2(x + Vec2(step(rng), step(rng)));
      double nearest = kInf;
      for (const Vec2& v : graph.vertices)
        if (inside(v)) nearest = std::min(nearest, (x - v).squaredNorm());
      for (const auto& [a, b] : graph.segments) {
        if (!inside(a) && !inside(b)) continue;
        const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        nearest = std::min(nearest, (x - (a + t * (b - a))).squaredNorm());
      }
      const double expected = 0.5 * params.k_goal * (x - goal).squaredNorm() +
                              (std::isfinite(nearest) ? 0.5 * params.k_vor * nearest : 0.0);
      ASSERT_NEAR(sampler->potential(x, max_cost), expected, 1e-9 * std::max(1.0, expected))
          << "x = " << x.transpose() << ", max_cost " << max_cost;
    }
  }
}

TEST(PotentialInformedSampler, LiteralPotentialClosedForm) {
  const test::Problem p = test::make_problem(test::simple_scene());
  auto sampler = ready_sampler(p, Mode::Literal, 2.0, 0.5);
  const double min_clearance = p.world->robot().bounding_radius() + sampler->params().clearance_margin;
  const std::vector<Vec2> points = voronoi_vertices(*p.world, min_clearance);
  ASSERT_FALSE(points.empty());
  const Vec2 x(3.0, 7.0), goal = p.scene.goal.position();
  double expected = 0.5 * 2.0 * (x - goal).squaredNorm();
  for (const Vec2& v : points) expected += 0.5 * 0.5 * (x - v).squaredNorm();
  EXPECT_NEAR(sampler->potential(x, 1e9), expected, 1e-9 * expected);
}

TEST(PotentialInformedSampler, DescendedSamplesStayInsideTheEllipseAndFree) {
  for (const Mode mode : {Mode::Literal, Mode::Local}) {
    for (const Scene& scene : {test::simple_scene(), test::normal_scene(), test::hard_scene()}) {
      const test::Problem p = test::make_problem(scene);
      PotentialParams params;
      params.mode = mode;
      params.max_steps = 20;
      params.step_length = 0.1;
      auto sampler = make_sampler(p, params);
      const double direct = (scene.start.position() - scene.goal.position()).norm();
      const double max_cost = 1.15 * direct;
      ob::ScopedState<> s(p.si);
      int moved = 0;
      for (int i = 0; i < 400; ++i) {
        ASSERT_TRUE(sampler->sampleUniform(s.get(), ob::Cost(max_cost)));
        const Vec2 before = to_pose(*p.si->getStateSpace(), s.get()).position();
        const double u_before = sampler->potential(before, max_cost);
        const int steps = sampler->descend(s.get(), 0.0, max_cost);
        const Pose2 after = to_pose(*p.si->getStateSpace(), s.get());
        EXPECT_LT(sampler->ellipse_cost(after.position()), max_cost);
        EXPECT_TRUE(scene.bounds.contains(after.position()));
        if (steps > 0) {
          ++moved;
          EXPECT_TRUE(p.world->is_valid(after, params.clearance_margin));
          EXPECT_LT(sampler->potential(after.position(), max_cost), u_before);
          EXPECT_LE((after.position() - before).norm(), steps * params.step_length + 1e-9);
        } else {
          EXPECT_EQ(after.position(), before);
        }
      }
      EXPECT_GT(moved, 40) << scene.name;  // the descent does act
    }
  }
}

// Local mode's descent against one computed here by brute force: the nearest eligible point of the
// whole graph (no index), the step rule of PotentialInformedSampler's file comment and the world's test
// with the margin at every step. Steps of 0.2 m cross cells of the sampler's index, the informed set
// shrinks and grows again, and the starts include points off the graph's bounding box.
TEST(PotentialInformedSampler, LocalDescentMatchesABruteForceDescent) {
  for (const Scene& scene : {test::obstacle_scene(), test::hard_scene()}) {
    const test::Problem p = test::make_problem(scene);
    PotentialParams params;
    params.mode = Mode::Local;
    params.max_steps = 8;
    params.step_length = 0.2;
    auto sampler = make_sampler(p, params);
    const VoronoiGraph graph =
        voronoi_graph(*p.world, p.world->robot().bounding_radius() + params.clearance_margin);
    const Vec2 goal = scene.goal.position();
    const double direct = (scene.start.position() - goal).norm();
    const auto gradient = [&](const Vec2& x, double max_cost, double* u) {
      const auto inside = [&](const Vec2& v) {
        return !std::isfinite(max_cost) || sampler->ellipse_cost(v) < max_cost;
      };
      double nearest = std::numeric_limits<double>::infinity();
      Vec2 attractor = x;
      const auto offer = [&](const Vec2& q) {
        if ((x - q).squaredNorm() < nearest) nearest = (x - q).squaredNorm(), attractor = q;
      };
      for (const Vec2& v : graph.vertices)
        if (inside(v)) offer(v);
      for (const auto& [a, b] : graph.segments)
        if (inside(a) || inside(b))
          offer(a + std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0) * (b - a));
      *u =
          0.5 * params.k_goal * (x - goal).squaredNorm() + 0.5 * params.k_vor * (x - attractor).squaredNorm();
      return Vec2(params.k_goal * (x - goal) + params.k_vor * (x - attractor));
    };
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> coord(scene.bounds.min.x(), scene.bounds.max.x());
    ob::ScopedState<> s(p.si);
    int moved = 0;
    for (const double max_cost :
         {std::numeric_limits<double>::infinity(), 1.5 * direct, 1.2 * direct, 1.05 * direct, 1.3 * direct}) {
      for (int i = 0; i < 300; ++i) {
        const Vec2 start(coord(rng), coord(rng));
        from_pose(*p.si->getStateSpace(), Pose2{start.x(), start.y(), 0.0}, s.get());
        const int steps = sampler->descend(s.get(), 0.0, max_cost);
        Vec2 x = start;
        double u = 0.0;
        Vec2 g = gradient(x, max_cost, &u);
        int expected = 0;
        for (; expected < params.max_steps && g.norm() > 1e-12; ++expected) {
          const Vec2 y = x - (params.step_length / g.norm()) * g;
          double u_next = 0.0;
          const Vec2 g_next = gradient(y, max_cost, &u_next);
          if (!(sampler->ellipse_cost(y) < max_cost) || !(u_next < u) || !scene.bounds.contains(y) ||
              !p.world->is_valid(Pose2{y.x(), y.y(), 0.0}, params.clearance_margin))
            break;
          x = y, u = u_next, g = g_next;
        }
        ASSERT_EQ(steps, expected) << scene.name << " from " << start.transpose() << ", max_cost "
                                   << max_cost;
        EXPECT_NEAR((to_pose(*p.si->getStateSpace(), s.get()).position() - x).norm(), 0.0, 1e-9);
        moved += steps > 1;
      }
    }
    EXPECT_GT(moved, 300) << scene.name;  // many descents take several steps
  }
}

// Edges mode: replaced samples lie on the graph's segments, free with the margin and in the shell; the
// share of samples on the narrow segments matches the weights length x clearance^-exponent computed
// here by brute force over the segments.
TEST(PotentialInformedSampler, EdgeSamplesFollowTheClearanceWeights) {
  const test::Problem p = test::make_problem(test::normal_scene());
  for (const double exponent : {0.0, 2.0}) {
    SCOPED_TRACE(exponent);
    PotentialParams params;
    params.mode = Mode::Edges;
    params.attraction_probability = 0.9;
    params.clearance_exponent = exponent;
    auto sampler = make_sampler(p, params);
    const auto graph = voronoi_graph(*p.world, p.world->robot().bounding_radius() + params.clearance_margin);
    ASSERT_GT(graph.segments.size(), 20u);
    std::vector<double> clearance, weight;
    for (const auto& [a, b] : graph.segments) {
      clearance.push_back(std::max(p.world->point_clearance(0.5 * (a + b)), 1e-3));
      weight.push_back((b - a).norm() * std::pow(clearance.back(), -exponent));
    }
    std::vector<double> sorted = clearance;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    double narrow_weight = 0.0, total_weight = 0.0;
    for (size_t i = 0; i < weight.size(); ++i) {
      total_weight += weight[i];
      if (clearance[i] < median) narrow_weight += weight[i];
    }
    ob::ScopedState<> s(p.si);
    int on_graph = 0, narrow = 0;
    const int n = 4000;
    for (int k = 0; k < n; ++k) {
      ASSERT_TRUE(sampler->sampleUniform(s.get(), ob::Cost(std::numeric_limits<double>::infinity())));
      const Pose2 x = to_pose(*p.si->getStateSpace(), s.get());
      double best = std::numeric_limits<double>::infinity();
      size_t nearest = 0;
      for (size_t i = 0; i < graph.segments.size(); ++i) {
        const auto& [a, b] = graph.segments[i];
        const double t = std::clamp((x.position() - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        const double d = (x.position() - (a + t * (b - a))).norm();
        if (d < best) best = d, nearest = i;
      }
      if (best > 1e-9) continue;
      ++on_graph;
      narrow += clearance[nearest] < median;
      EXPECT_TRUE(p.world->is_valid(x, params.clearance_margin));
    }
    // Uniform samples land on a segment with probability 0: these are the replaced ones.
    EXPECT_NEAR(on_graph / static_cast<double>(n), 0.9, 0.03);
    EXPECT_NEAR(narrow / static_cast<double>(on_graph), narrow_weight / total_weight, 0.03);
  }
}

// Informed: Edges samples stay inside the ellipse; EdgesThenLocal samples on the graph only while no
// solution exists (its informed samples are descended, which lands on a segment with probability 0).
TEST(PotentialInformedSampler, EdgeSamplesInTheInformedSet) {
  const test::Problem p = test::make_problem(test::normal_scene());
  const auto graph =
      voronoi_graph(*p.world, p.world->robot().bounding_radius() + PotentialParams{}.clearance_margin);
  const auto on_graph = [&](const Vec2& x) {
    for (const auto& [a, b] : graph.segments) {
      const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      if ((x - (a + t * (b - a))).norm() < 1e-9) return true;
    }
    return false;
  };
  const double max_cost = 1.1 * (p.scene.start.position() - p.scene.goal.position()).norm();
  for (const Mode mode : {Mode::Edges, Mode::EdgesThenLocal}) {
    PotentialParams params;
    params.mode = mode;
    params.attraction_probability = 0.9;
    auto sampler = make_sampler(p, params);
    ob::ScopedState<> s(p.si);
    int informed_on_graph = 0, uninformed_on_graph = 0;
    for (int k = 0; k < 500; ++k) {
      ASSERT_TRUE(sampler->sampleUniform(s.get(), ob::Cost(max_cost)));
      const Vec2 x = to_pose(*p.si->getStateSpace(), s.get()).position();
      EXPECT_LT(sampler->ellipse_cost(x), max_cost);
      informed_on_graph += on_graph(x);
      ASSERT_TRUE(sampler->sampleUniform(s.get(), ob::Cost(std::numeric_limits<double>::infinity())));
      uninformed_on_graph += on_graph(to_pose(*p.si->getStateSpace(), s.get()).position());
    }
    EXPECT_GT(uninformed_on_graph, 400);
    if (mode == Mode::Edges)
      EXPECT_GT(informed_on_graph, 100);  // the ellipse holds part of the graph
    else
      EXPECT_EQ(informed_on_graph, 0);
  }
}

TEST(PotentialInformedSampler, InformedSamplesAreUniformInTheEllipse) {
  // Both the sampler's own ellipse sampling and OMPL's PathLengthDirectInfSampler against the
  // ellipse's closed-form moments: start (1.5, 1.5), goal (14.5, 14.5) on the 16 x 16 m simple
  // scene, so the centre is (8, 8) and the major axis the diagonal.
  const Vec2 centre(8.0, 8.0), axis = Vec2(1.0, 1.0).normalized(), normal(-axis.y(), axis.x());
  const double focal = std::sqrt(2.0) * 13.0;
  for (const bool own : {true, false}) {
    // 20: the ellipse lies inside the bounds (sampled in the ellipse); 40: it holds them (in the bounds).
    for (const double max_cost : {20.0, 40.0}) {
      const test::Problem p = test::make_problem(test::simple_scene());
      PotentialParams params;
      params.attraction_probability = 0.0;
      params.planar_ellipse_sampling = own;
      auto sampler = make_sampler(p, params);
      ob::ScopedState<> s(p.si);
      constexpr int kSamples = 20000;
      Vec2 mean = Vec2::Zero();
      double major2 = 0.0, minor2 = 0.0;
      for (int i = 0; i < kSamples; ++i) {
        ASSERT_TRUE(sampler->sampleUniform(s.get(), ob::Cost(max_cost)));
        const Vec2 x(s[0], s[1]);
        ASSERT_LT((x - Vec2(1.5, 1.5)).norm() + (x - Vec2(14.5, 14.5)).norm(), max_cost);
        ASSERT_TRUE(x.x() >= 0.0 && x.x() <= 16.0 && x.y() >= 0.0 && x.y() <= 16.0);
        mean += x / kSamples;
        major2 += std::pow((x - centre).dot(axis), 2) / kSamples;
        minor2 += std::pow((x - centre).dot(normal), 2) / kSamples;
      }
      // Both sets are symmetric about the centre: the mean's standard error is at most 5 / sqrt(20000)
      // = 0.035 m per axis, so 0.15 m is over 4 of them (a bias of a sampler bug is larger).
      EXPECT_LT((mean - centre).norm(), 0.15) << "own " << own << ", cost " << max_cost;
      if (max_cost == 20.0) {  // uniform in an ellipse of semi-axes a, b: E[u^2] = a^2 / 4, E[v^2] = b^2 / 4
        const double a = 0.5 * max_cost, b = 0.5 * std::sqrt(max_cost * max_cost - focal * focal);
        EXPECT_NEAR(major2, a * a / 4.0, 0.04 * a * a / 4.0) << "own " << own;
        EXPECT_NEAR(minor2, b * b / 4.0, 0.04 * b * b / 4.0) << "own " << own;
      } else {  // semi-minor axis 17.8 m: the ellipse holds the square, uniform there: E[u^2] = E[v^2] = 16^2
                // / 12
        EXPECT_NEAR(major2, 64.0 / 3.0, 0.04 * 64.0 / 3.0) << "own " << own;
        EXPECT_NEAR(minor2, 64.0 / 3.0, 0.04 * 64.0 / 3.0) << "own " << own;
      }
    }
  }
}

TEST(PotentialInformedSampler, SE2InformedSetScalesWithThePositionWeight) {
  // On OMPL's SE(2) with weights (w_p, 2) a path of cost c moves at most c / w_p in the plane:
  // the informed positions are the ellipse of transverse diameter c / w_p, here 20 m for every w_p
  // (foci (1.5, 1.5) and (14.5, 14.5), inside the 16 x 16 m bounds). Checked by the ellipse's
  // closed-form moments, for w_p below 1 (the unscaled ellipse would be empty) and above (too large).
  // The yaw weight 2 keeps OMPL's weighted space measure, which caps the informed one, above it.
  const Vec2 s0(1.5, 1.5), g0(14.5, 14.5), centre(8.0, 8.0), axis = Vec2(1.0, 1.0).normalized();
  const double focal = std::sqrt(2.0) * 13.0, length = 20.0;
  const double a = 0.5 * length, b = 0.5 * std::sqrt(length * length - focal * focal);
  for (const double w : {0.5, 2.0})
    for (const bool own : {true, false}) {
      auto space = std::make_shared<ob::SE2StateSpace>();
      ob::RealVectorBounds bounds(2);
      bounds.setLow(0.0);
      bounds.setHigh(16.0);
      space->setBounds(bounds);
      space->setSubspaceWeight(0, w);
      space->setSubspaceWeight(1, 2.0);
      auto si = std::make_shared<ob::SpaceInformation>(space);
      si->setStateValidityChecker([](const ob::State*) { return true; });
      si->setup();
      auto pdef = std::make_shared<ob::ProblemDefinition>(si);
      ob::ScopedState<> start(space), goal(space);
      start[0] = s0.x(), start[1] = s0.y(), start[2] = 0.3, goal[0] = g0.x(), goal[1] = g0.y(),
      goal[2] = -1.0;
      pdef->setStartAndGoalStates(start, goal);
      pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
      PotentialParams params;
      params.attraction_probability = 0.0;
      params.planar_ellipse_sampling = own;
      PotentialInformedSampler sampler(pdef, 100, std::make_shared<const VoronoiGraph>(), params);
      const double max_cost = w * length;
      ob::ScopedState<> x(space);
      constexpr int kSamples = 20000;
      double major2 = 0.0, minor2 = 0.0;
      for (int i = 0; i < kSamples; ++i) {
        ASSERT_TRUE(sampler.sampleUniform(x.get(), ob::Cost(max_cost))) << "w_p " << w << ", own " << own;
        const Vec2 p(x[0], x[1]);
        ASSERT_LT((p - s0).norm() + (p - g0).norm(), length) << "w_p " << w << ", own " << own;
        major2 += std::pow((p - centre).dot(axis), 2) / kSamples;
        minor2 += std::pow((p - centre).dot(Vec2(-axis.y(), axis.x())), 2) / kSamples;
      }
      EXPECT_NEAR(major2, a * a / 4.0, 0.04 * a * a / 4.0) << "w_p " << w << ", own " << own;
      EXPECT_NEAR(minor2, b * b / 4.0, 0.04 * b * b / 4.0) << "w_p " << w << ", own " << own;
      // The measure: the planar ellipse's area times SO(2)'s 2 pi (below the space's); the heuristic:
      // w_p times the planar length through the state, a lower bound of the weighted distance.
      ASSERT_GT(space->getMeasure(), M_PI * a * b * 2.0 * M_PI);
      EXPECT_NEAR(sampler.getInformedMeasure(ob::Cost(max_cost)), M_PI * a * b * 2.0 * M_PI, 1e-9 * a * b);
      x[0] = 4.0, x[1] = 9.0;
      const double through = (Vec2(4.0, 9.0) - s0).norm() + (Vec2(4.0, 9.0) - g0).norm();
      EXPECT_NEAR(sampler.heuristicSolnCost(x.get()).value(), w * through, 1e-12 * through);
    }
}

TEST(PotentialInformedSampler, UninformedSamplesCoverTheBounds) {
  const test::Problem p = test::make_problem(test::simple_scene());
  auto sampler = make_sampler(p, PotentialParams{});
  ob::ScopedState<> s(p.si);
  Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int i = 0; i < 2000; ++i) {
    ASSERT_TRUE(sampler->sampleUniform(s.get(), ob::Cost(std::numeric_limits<double>::infinity())));
    const Vec2 x = to_pose(*p.si->getStateSpace(), s.get()).position();
    ASSERT_TRUE(p.scene.bounds.contains(x));
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  EXPECT_LT(lo.maxCoeff(), 0.5);
  EXPECT_GT(hi.minCoeff(), 15.5);
}

TEST(PotentialInformedSampler, ForwardsTheInformedMeasure) {
  const test::Problem p = test::make_problem(test::simple_scene());
  auto sampler = make_sampler(p, PotentialParams{});
  ob::ScopedState<> s(p.si);
  sampler->sampleUniform(s.get(), ob::Cost(30.0));
  ob::PathLengthDirectInfSampler reference(p.pdef, 100);
  EXPECT_TRUE(sampler->hasInformedMeasure());
  for (const double c : {19.0, 25.0, 40.0})
    EXPECT_DOUBLE_EQ(sampler->getInformedMeasure(ob::Cost(c)), reference.getInformedMeasure(ob::Cost(c)));
  ob::ScopedState<> x(p.si);
  x[0] = 4.0;
  x[1] = 9.0;
  EXPECT_DOUBLE_EQ(sampler->heuristicSolnCost(x.get()).value(), reference.heuristicSolnCost(x.get()).value());
}

TEST(PotentialParams, RejectsOutOfRangeValues) {
  PotentialParams p;
  p.attraction_probability = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.step_length = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.max_steps = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.clearance_exponent = -0.5;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_NO_THROW(PotentialParams{}.validate());
}

void expect_valid_solution(const test::Problem& p) {
  auto path = std::dynamic_pointer_cast<ompl::geometric::PathGeometric>(p.pdef->getSolutionPath());
  ASSERT_TRUE(path);
  const auto& space = *p.si->getStateSpace();
  ASSERT_GE(path->getStateCount(), 2u);
  for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i)
    EXPECT_TRUE(
        p.world->is_motion_valid(to_pose(space, path->getState(i)), to_pose(space, path->getState(i + 1))));
  EXPECT_LT((to_pose(space, path->getStates().back()).position() - p.scene.goal.position()).norm(),
            p.scene.goal_tolerance + 1e-9);
}

TEST(PotentialInformedObjective, DrivesOmplRRTstarInformedSampling) {
  const test::Problem p = test::make_problem(test::simple_scene());
  PotentialParams params;
  params.attraction_probability = 0.5;
  p.pdef->setOptimizationObjective(std::make_shared<PotentialInformedObjective>(p.si, p.world, params));
  auto planner = std::make_shared<ompl::geometric::RRTstar>(p.si);
  planner->setInformedSampling(true);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  EXPECT_EQ(planner->solve(ob::IterationTerminationCondition(3000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_valid_solution(p);
}

TEST(PotentialInformedObjective, DrivesOmplBITstar) {
  const test::Problem p = test::make_problem(test::simple_scene());
  p.pdef->setOptimizationObjective(std::make_shared<PotentialInformedObjective>(p.si, p.world));
  auto planner = std::make_shared<ompl::geometric::BITstar>(p.si);
  planner->setProblemDefinition(p.pdef);
  planner->setup();
  EXPECT_EQ(planner->solve(ob::IterationTerminationCondition(2000)), ob::PlannerStatus::EXACT_SOLUTION);
  expect_valid_solution(p);
}

}  // namespace
}  // namespace amrrt
