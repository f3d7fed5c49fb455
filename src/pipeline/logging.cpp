#include "amrrt/pipeline/logging.hpp"

#include <ompl/util/Console.h>

#include <utility>

#include "support/enum_names.hpp"

namespace amrrt {
namespace {

// OMPL's level of each LogLevel, read in both directions.
constexpr std::pair<LogLevel, ompl::msg::LogLevel> kOmplLevels[] = {{LogLevel::Debug, ompl::msg::LOG_DEBUG},
                                                                    {LogLevel::Info, ompl::msg::LOG_INFO},
                                                                    {LogLevel::Warning, ompl::msg::LOG_WARN},
                                                                    {LogLevel::Error, ompl::msg::LOG_ERROR},
                                                                    {LogLevel::None, ompl::msg::LOG_NONE}};

}  // namespace

void set_log_level(LogLevel level) {
  ompl::msg::setLogLevel(support::lookup(kOmplLevels, level, ompl::msg::LOG_INFO));
}

LogLevel log_level() {
  const ompl::msg::LogLevel ompl_level = ompl::msg::getLogLevel();
  // OMPL's developer levels print at least what Debug does.
  if (ompl_level <= ompl::msg::LOG_DEBUG) return LogLevel::Debug;
  for (const auto& [level, ompl_value] : kOmplLevels)
    if (ompl_value == ompl_level) return level;
  return LogLevel::Info;
}

}  // namespace amrrt
