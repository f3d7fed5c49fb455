#pragma once
/// @file
/// The library's console output switch. The planners print through OMPL's logger (its "Info:",
/// "Warning:" and "Error:" lines); this sets its level without including OMPL.
/// Thread safety: process-wide; set it before planning (OMPL reads the level without a lock).

namespace amrrt {

/// Least severe messages printed: Debug prints everything, None nothing. OMPL's default is Info.
enum class LogLevel { Debug, Info, Warning, Error, None };

/// Sets the level of every later message of the library (OMPL's included).
void set_log_level(LogLevel level);

/// The current level.
LogLevel log_level();

}  // namespace amrrt
