// Tests of the internal name tables (support/enum_names.hpp) and of every to_string built on them:
// each enumerator has its documented name, and the OMPL log levels map both ways.
#include <gtest/gtest.h>
#include <ompl/util/Console.h>

#include <string>
#include <utility>

#include "amrrt/path_optimization/bspline_optimizer.hpp"
#include "amrrt/pipeline/logging.hpp"
#include "amrrt/pipeline/replanner.hpp"
#include "support/enum_names.hpp"

namespace amrrt {
namespace {

enum class Colour { Red, Green, Blue };

TEST(EnumNames, NamesAndLookupsFallBackForUnlistedValues) {
  static constexpr const char* kNames[] = {"red", "green"};  // Blue is past the end
  EXPECT_EQ(support::enum_name(kNames, Colour::Red), "red");
  EXPECT_EQ(support::enum_name(kNames, Colour::Green), "green");
  EXPECT_EQ(support::enum_name(kNames, Colour::Blue), "unknown");
  static constexpr std::pair<Colour, int> kCodes[] = {{Colour::Blue, 7}};
  EXPECT_EQ(support::lookup(kCodes, Colour::Blue, -1), 7);
  EXPECT_EQ(support::lookup(kCodes, Colour::Red, -1), -1);
}

template <class Enum>
void expect_names(std::initializer_list<std::pair<Enum, const char*>> expected) {
  for (const auto& [value, name] : expected) EXPECT_EQ(to_string(value), name);
}

TEST(EnumNames, EveryEnumeratorHasItsName) {
  expect_names<BSplineSolver>({{BSplineSolver::Lbfgs, "LD_LBFGS"},
                               {BSplineSolver::TruncatedNewton, "LD_TNEWTON_PRECOND_RESTART"},
                               {BSplineSolver::Mma, "LD_MMA"},
                               {BSplineSolver::Slsqp, "LD_SLSQP"}});
  expect_names<BSplineConstrainedSolver>(
      {{BSplineConstrainedSolver::AugmentedLagrangianLbfgs, "augmented_lagrangian+LD_LBFGS"},
       {BSplineConstrainedSolver::Slsqp, "LD_SLSQP"}});
  expect_names<SmoothingOutcome>({{SmoothingOutcome::Optimized, "optimized"},
                                  {SmoothingOutcome::OptimizedAfterRetry, "optimized_after_retry"},
                                  {SmoothingOutcome::CurvatureLimitNotMet, "curvature_limit_not_met"},
                                  {SmoothingOutcome::ReturnedInput, "returned_input"},
                                  {SmoothingOutcome::InputInCollision, "input_in_collision"},
                                  {SmoothingOutcome::TimeLimitReached, "time_limit_reached"}});
  expect_names<ReplanStatus>({{ReplanStatus::Ok, "ok"},
                              {ReplanStatus::NoSafeSpeed, "no_safe_speed"},
                              {ReplanStatus::DeadlineExceeded, "deadline_exceeded"},
                              {ReplanStatus::Cancelled, "cancelled"},
                              {ReplanStatus::NoPath, "no_path"},
                              {ReplanStatus::InvalidStart, "invalid_start"},
                              {ReplanStatus::InvalidGoal, "invalid_goal"},
                              {ReplanStatus::Failed, "failed"}});
  expect_names<PathSource>({{PathSource::Spline, "spline"},
                            {PathSource::CurvatureBoundedArcs, "curvature-bounded arcs"},
                            {PathSource::RawPolyline, "raw polyline"},
                            {PathSource::RoundedPolyline, "rounded polyline"}});
  expect_names<MotionPlanStatus>({{MotionPlanStatus::Ok, "ok"},
                                  {MotionPlanStatus::InvalidStart, "invalid_start"},
                                  {MotionPlanStatus::InvalidGoal, "invalid_goal"},
                                  {MotionPlanStatus::NoPath, "no_path"},
                                  {MotionPlanStatus::NoSafeSpeed, "no_safe_speed"},
                                  {MotionPlanStatus::Failed, "failed"},
                                  {MotionPlanStatus::Cancelled, "cancelled"}});
  // One past the last enumerator is not listed.
  EXPECT_EQ(to_string(static_cast<ReplanStatus>(static_cast<int>(ReplanStatus::Failed) + 1)), "unknown");
}

TEST(EnumNames, LogLevelsMapToOmplsBothWays) {
  const std::pair<LogLevel, ompl::msg::LogLevel> expected[] = {{LogLevel::Debug, ompl::msg::LOG_DEBUG},
                                                               {LogLevel::Info, ompl::msg::LOG_INFO},
                                                               {LogLevel::Warning, ompl::msg::LOG_WARN},
                                                               {LogLevel::Error, ompl::msg::LOG_ERROR},
                                                               {LogLevel::None, ompl::msg::LOG_NONE}};
  for (const auto& [level, ompl_level] : expected) {
    set_log_level(level);
    EXPECT_EQ(ompl::msg::getLogLevel(), ompl_level);
    ompl::msg::setLogLevel(ompl_level);
    EXPECT_EQ(log_level(), level);
  }
  for (const ompl::msg::LogLevel developer : {ompl::msg::LOG_DEV1, ompl::msg::LOG_DEV2}) {
    ompl::msg::setLogLevel(developer);
    EXPECT_EQ(log_level(), LogLevel::Debug);
  }
  set_log_level(LogLevel::Warning);
}

}  // namespace
}  // namespace amrrt
