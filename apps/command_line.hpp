#pragma once
/// @file
/// The one way the amrrt apps read their command line: CommandLine walks argv option by
/// option, gives each option's value as text or parsed (the whole text, with an error naming
/// the option), collects the positional arguments, and handles --help; parse_command_line
/// runs an app's parse function and turns any ArgumentError into the usage error every app
/// reports the same way: "PROGRAM: message", a blank line and the usage text on stderr, exit
/// status 2. run_tool and the kExit* statuses give every tool the same exit-status convention,
/// output_path the same safe output file names.
///
/// An app's parse function reads top to bottom:
/// @code
///   Options parse_arguments(amrrt::apps::CommandLine& args) {
///     Options o;
///     while (args.next()) {
///       if (args.is("--out-dir")) o.out_dir = args.value();
///       else if (args.is("--seed")) o.seed = args.seed_value();
///       else args.collect_positional();
///     }
///     if (args.positionals().size() != 1) throw amrrt::apps::ArgumentError("give one scene");
///     o.scene = args.positionals().front();
///     return o;
///   }
///   int main(int argc, char** argv) {
///     const Options o = amrrt::apps::parse_command_line(argc, argv, "amrrt_x", kUsage, parse_arguments);
///     ...
///   }
/// @endcode
///
/// Units are those of the option (the parse functions of bench_support.hpp do the parsing).

#include <cstdint>
#include <exception>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "bench_support.hpp"

namespace amrrt::apps {

/// A cursor over the arguments argv[1..argc-1] (copied at construction), one option or
/// positional argument at a time.
class CommandLine {
 public:
  /// @param program the app's name, the prefix of its error messages (for example "amrrt_plan").
  /// @param usage the complete help text, printed by --help and after a usage error.
  CommandLine(int argc, const char* const* argv, std::string program, std::string usage);

  /// Moves to the next argument; false when there is none left. "--help" and "-h" print the
  /// usage to stdout and exit the process with status 0.
  bool next();

  /// The current argument (the option itself while its value is being read).
  const std::string& argument() const { return argument_; }

  /// True when the current argument is exactly `option`.
  bool is(const char* option) const { return argument_ == option; }

  /// True when the current argument starts with `prefix` (for example "--benchmark_").
  bool starts_with(const std::string& prefix) const { return argument_.rfind(prefix, 0) == 0; }

  /// Consumes and returns the argument after the current option: its value, taken as is
  /// (it may start with '-', as a negative number does).
  /// @throws ArgumentError "OPTION needs a value" when the option is the last argument.
  std::string value();

  /// The option's value parsed whole as an integer in [lo, hi] (parse_unsigned).
  /// @throws ArgumentError naming the option for a missing, malformed or out-of-range value.
  std::uint64_t unsigned_value(std::uint64_t lo, std::uint64_t hi);

  /// The option's value parsed whole as a finite number in `range` (parse_number).
  /// @throws ArgumentError naming the option for a missing, malformed or out-of-range value.
  double number_value(const NumberRange& range);

  /// The option's value as a positive, finite number of seconds (parse_positive_seconds).
  /// @throws ArgumentError naming the option otherwise.
  double seconds_value();

  /// The option's value as a run seed in [1, 2^32 - 1] (parse_seed).
  /// @throws ArgumentError naming the option otherwise.
  std::uint32_t seed_value();

  /// The option's value as a seed set "N", "A-B" or a comma list (parse_seed_set).
  /// @throws ArgumentError naming the option otherwise.
  std::vector<std::uint32_t> seed_set_value();

  /// The option's value as a comma-separated list without empty items (split_list).
  /// @throws ArgumentError naming the option otherwise.
  std::vector<std::string> list_value();

  /// The option's value, which must be one of `choices`.
  /// @throws ArgumentError naming the option and the choices otherwise.
  std::string choice_value(const std::vector<std::string>& choices);

  /// For an argument no option of the app matched: keeps it as a positional argument, unless
  /// it starts with '-'. @throws ArgumentError "unknown option 'ARG'" for an option.
  void collect_positional();

  /// The positional arguments collected so far, in command-line order.
  const std::vector<std::string>& positionals() const { return positionals_; }

  const std::string& program() const { return program_; }
  const std::string& usage() const { return usage_; }

  /// Prints "PROGRAM: message", a blank line and the usage to stderr and exits with status 2.
  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::vector<std::string> arguments_;  // argv[1..argc-1]
  std::size_t next_ = 0;                // index in arguments_ of the argument after the current one
  std::string argument_;
  std::vector<std::string> positionals_;
  std::string program_;
  std::string usage_;
};

/// The exit statuses of every amrrt tool; each --help states them (kExitStatusHelp).
inline constexpr int kExitSolved = 0;      ///< solved: a path, a safe profile, a successful drive
inline constexpr int kExitNoSolution = 1;  ///< no solution, or the result is unsafe
inline constexpr int kExitBadInput = 2;    ///< bad arguments or input, or any error that stops the tool
/// The paragraph each tool's --help ends with.
inline constexpr const char* kExitStatusHelp =
    "exit status: 0 solved, 1 no solution or unsafe, 2 bad arguments or input (or another error)\n";

/// DIR/STEM + suffix, STEM being amrrt::safe_file_stem(name): a scene name never places a file
/// outside `dir` (no separator, no "..", never absolute).
std::string output_path(const std::string& dir, const std::string& name, const std::string& suffix);

/// Runs `body` (a callable returning the tool's exit status). Any exception it throws is printed
/// as "PROGRAM: what" on stderr and gives kExitBadInput.
template <class Body>
int run_tool(const std::string& program, Body&& body) {
  try {
    return std::forward<Body>(body)();
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
  }
  return kExitBadInput;
}

/// Runs `parse` (a callable taking CommandLine& and returning the app's options) over argv and
/// returns what it returns. An ArgumentError thrown by `parse` or by the CommandLine becomes a
/// usage error: CommandLine::fail, exit status 2.
template <class Parse>
auto parse_command_line(int argc, const char* const* argv, const std::string& program,
                        const std::string& usage, Parse&& parse) {
  CommandLine args(argc, argv, program, usage);
  try {
    return std::forward<Parse>(parse)(args);
  } catch (const ArgumentError& e) {
    args.fail(e.what());
  }
}

}  // namespace amrrt::apps
