#include "amrrt/pipeline/logging.hpp"

#include <ompl/util/Console.h>

namespace amrrt {

void set_log_level(LogLevel level) {
  switch (level) {
    case LogLevel::Debug:
      ompl::msg::setLogLevel(ompl::msg::LOG_DEBUG);
      return;
    case LogLevel::Info:
      ompl::msg::setLogLevel(ompl::msg::LOG_INFO);
      return;
    case LogLevel::Warning:
      ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
      return;
    case LogLevel::Error:
      ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
      return;
    case LogLevel::None:
      ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
      return;
  }
}

LogLevel log_level() {
  switch (ompl::msg::getLogLevel()) {
    case ompl::msg::LOG_DEV2:
    case ompl::msg::LOG_DEV1:
    case ompl::msg::LOG_DEBUG:
      return LogLevel::Debug;
    case ompl::msg::LOG_INFO:
      return LogLevel::Info;
    case ompl::msg::LOG_WARN:
      return LogLevel::Warning;
    case ompl::msg::LOG_ERROR:
      return LogLevel::Error;
    case ompl::msg::LOG_NONE:
      return LogLevel::None;
  }
  return LogLevel::Info;
}

}  // namespace amrrt
