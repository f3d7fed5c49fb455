#include "command_line.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "amrrt/scene/scene_io.hpp"

namespace amrrt::apps {

CommandLine::CommandLine(int argc, const char* const* argv, std::string program, std::string usage)
    : program_(std::move(program)), usage_(std::move(usage)) {
  for (int i = 1; i < argc; ++i) arguments_.emplace_back(argv[i]);
}

bool CommandLine::next() {
  if (next_ >= arguments_.size()) return false;
  argument_ = arguments_[next_++];
  if (argument_ == "--help" || argument_ == "-h") {
    std::cout << usage_;
    std::cout.flush();
    std::exit(0);
  }
  return true;
}

std::string CommandLine::value() {
  if (next_ >= arguments_.size()) throw ArgumentError(argument_ + " needs a value");
  return arguments_[next_++];
}

std::uint64_t CommandLine::unsigned_value(std::uint64_t lo, std::uint64_t hi) {
  return parse_unsigned(value(), argument_, lo, hi);
}

double CommandLine::number_value(const NumberRange& range) { return parse_number(value(), argument_, range); }

double CommandLine::seconds_value() { return parse_positive_seconds(value(), argument_); }

std::uint32_t CommandLine::seed_value() { return parse_seed(value(), argument_); }

std::vector<std::uint32_t> CommandLine::seed_set_value() { return parse_seed_set(value(), argument_); }

std::vector<std::string> CommandLine::list_value() { return split_list(value(), argument_); }

std::string CommandLine::choice_value(const std::vector<std::string>& choices) {
  std::string text = value();
  std::string listed;
  for (const auto& choice : choices) {
    if (text == choice) return text;
    listed += (listed.empty() ? "" : ", ") + choice;
  }
  throw ArgumentError(argument_ + ": '" + text + "' is not one of " + listed);
}

void CommandLine::collect_positional() {
  if (!argument_.empty() && argument_[0] == '-') throw ArgumentError("unknown option '" + argument_ + "'");
  positionals_.push_back(argument_);
}

void CommandLine::fail(const std::string& message) const {
  std::cout.flush();
  std::cerr << program_ << ": " << message << "\n\n" << usage_;
  std::cerr.flush();
  std::exit(2);
}

std::string output_path(const std::string& dir, const std::string& name, const std::string& suffix) {
  return (std::filesystem::path(dir) / (safe_file_stem(name) + suffix)).string();
}

}  // namespace amrrt::apps
