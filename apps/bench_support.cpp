#include "bench_support.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "support/checked_int.hpp"

namespace amrrt::apps {

namespace {

std::string quoted(const std::string& text) { return "'" + text + "'"; }

std::string format_double(double value) {
  if (std::isnan(value)) return "";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

double parse_double_field(const std::string& text) {
  if (text.empty()) return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE)
    throw std::invalid_argument("not a number: " + text);
  return value;
}

std::string csv_escape(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string s = "\"";
  for (char c : field) {
    if (c == '"') s += '"';
    s += c;
  }
  return s + "\"";
}

// Splits CSV text into records of fields (RFC 4180: quoted fields may hold commas, quotes
// doubled, and line breaks). Returns each record with the 1-based line where it starts.
std::vector<std::pair<int, std::vector<std::string>>> csv_records(const std::string& text,
                                                                  const std::string& source) {
  std::vector<std::pair<int, std::vector<std::string>>> records;
  std::vector<std::string> fields;
  std::string field;
  bool in_quotes = false, record_started = false;
  int line = 1, record_line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (!record_started) {
      record_started = true;
      record_line = line;
    }
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"' && field.empty()) {
      in_quotes = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      fields.push_back(std::move(field));
      field.clear();
      records.emplace_back(record_line, std::move(fields));
      fields.clear();
      record_started = false;
      ++line;
    } else {
      field += c;
    }
  }
  if (in_quotes)
    throw ArgumentError(source + ":" + std::to_string(record_line) + ": unterminated quoted field");
  if (record_started) {
    fields.push_back(std::move(field));
    records.emplace_back(record_line, std::move(fields));
  }
  return records;
}

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> columns = {
      "scene",        "planner",      "seed",   "iteration_limit", "time_limit_s",
      "solved",       "exact",        "status", "path_length",     "reference_length",
      "length_ratio", "path_cost",    "nodes",  "iterations",      "ptc_evaluations",
      "time_s",       "cpu_time_s",   "clock",  "setup_time_s",    "t_1.10",
      "t_1.05",       "t_1.02",       "t_1.01", "error",           "improvements",
      "path",         "solve_setup_s"};
  return columns;
}

}  // namespace

std::uint64_t parse_unsigned(const std::string& text, const std::string& option, std::uint64_t lo,
                             std::uint64_t hi) {
  const std::string range =
      " (expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])";
  if (text.empty() || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
    throw ArgumentError(option + ": " + quoted(text) + " is not a non-negative integer" + range);
  errno = 0;
  const unsigned long long value = std::strtoull(text.c_str(), nullptr, 10);
  if (errno == ERANGE || value < lo || value > hi)
    throw ArgumentError(option + ": " + quoted(text) + " is out of range" + range);
  return value;
}

double parse_positive_seconds(const std::string& text, const std::string& option) {
  double value = std::numeric_limits<double>::quiet_NaN();
  try {
    value = text.empty() ? value : parse_double_field(text);
  } catch (const std::invalid_argument&) {
  }
  if (!(std::isfinite(value) && value > 0.0))
    throw ArgumentError(option + ": " + quoted(text) + " is not a positive, finite number of seconds");
  return value;
}

bool NumberRange::contains(double x) const {
  if (!std::isfinite(x)) return false;
  return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
}

std::string NumberRange::to_string() const {
  const auto end = [](double x) {
    if (std::isinf(x)) return std::string(x < 0 ? "-inf" : "inf");
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.15g", x);
    return std::string(buffer);
  };
  return (lo_open ? "(" : "[") + end(lo) + ", " + end(hi) + (hi_open ? ")" : "]");
}

double parse_number(const std::string& text, const std::string& option, const NumberRange& range) {
  double value = std::numeric_limits<double>::quiet_NaN();
  try {
    value = text.empty() ? value : parse_double_field(text);
  } catch (const std::invalid_argument&) {
  }
  if (!range.contains(value))
    throw ArgumentError(option + ": " + quoted(text) + " is not a finite number in " + range.to_string());
  return value;
}

std::uint32_t parse_seed(const std::string& text, const std::string& option) {
  return static_cast<std::uint32_t>(
      parse_unsigned(text, option, 1, std::numeric_limits<std::uint32_t>::max()));
}

std::vector<std::uint32_t> parse_seed_set(const std::string& text, const std::string& option) {
  std::set<std::uint32_t> seeds;
  const auto items = split_list(text, option);
  if (items.size() == 1 && items[0].find('-') == std::string::npos) {
    const auto count = parse_seed(items[0], option + " (seed count)");
    for (std::uint32_t s = 1; s <= count; ++s) seeds.insert(s);
    return {seeds.begin(), seeds.end()};
  }
  for (const auto& item : items) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.insert(parse_seed(item, option));
      continue;
    }
    const auto first = parse_seed(item.substr(0, dash), option);
    const auto last = parse_seed(item.substr(dash + 1), option);
    if (last < first) throw ArgumentError(option + ": empty seed range " + quoted(item));
    if (last - first > 10'000'000u)
      throw ArgumentError(option + ": seed range " + quoted(item) + " is too large");
    for (std::uint64_t s = first; s <= last; ++s) seeds.insert(static_cast<std::uint32_t>(s));
  }
  return {seeds.begin(), seeds.end()};
}

std::vector<std::string> split_list(const std::string& text, const std::string& option) {
  std::vector<std::string> items;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    if (item.empty()) throw ArgumentError(option + ": empty item in list " + quoted(text));
    items.push_back(item);
  }
  if (items.empty() || text.back() == ',')
    throw ArgumentError(option + ": empty item in list " + quoted(text));
  return items;
}

Shard parse_shard(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  if (slash == std::string::npos)
    throw ArgumentError(option + ": " + quoted(text) + " is not of the form i/n (for example 0/4)");
  Shard shard;
  shard.count = parse_unsigned(text.substr(slash + 1), option + " (shard count n)", 1, 1'000'000);
  shard.index = parse_unsigned(text.substr(0, slash), option + " (shard index i)", 0, shard.count - 1);
  return shard;
}

Summary summarize(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
               values.end());
  Summary s;
  s.count = values.size();
  if (values.empty()) {
    s.median = s.q1 = s.q3 = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  std::sort(values.begin(), values.end());
  const auto quantile = [&values](double p) {
    const double h = p * static_cast<double>(values.size() - 1);
    const size_t lo = amrrt::detail::checked_size(std::floor(h), "quantile rank");
    const size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.q1 = quantile(0.25);
  s.median = quantile(0.5);
  s.q3 = quantile(0.75);
  return s;
}

std::optional<double> time_to_reach(const std::vector<SolutionEvent>& improvements, double target_cost) {
  for (const auto& event : improvements)
    if (event.cost <= target_cost) return event.time_s;
  return std::nullopt;
}

std::optional<double> iterations_to_reach(const std::vector<SolutionEvent>& improvements,
                                          double target_cost) {
  for (const auto& event : improvements)
    if (event.cost <= target_cost) return static_cast<double>(event.iteration);
  return std::nullopt;
}

double sign_test_p(std::size_t wins, std::size_t losses) {
  const std::size_t n = wins + losses, k = std::min(wins, losses);
  if (n == 0) return 1.0;
  // P(X <= k) for X ~ Binomial(n, 1/2), summed in log space (n may be in the hundreds).
  double tail = 0.0;
  for (std::size_t i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     static_cast<double>(n) * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

std::string csv_header() {
  std::string s;
  for (const auto& column : csv_columns()) s += (s.empty() ? "" : ",") + column;
  return s + "\n";
}

std::string csv_row(const RunResult& r) {
  const double reference_length = r.reference_length;
  const double ratio = r.exact ? r.path_length / reference_length : std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> f = {r.scene,
                                r.planner,
                                std::to_string(r.seed),
                                std::to_string(r.iteration_limit),
                                format_double(r.time_limit_s),
                                r.solved ? "1" : "0",
                                r.exact ? "1" : "0",
                                r.status,
                                format_double(r.path_length),
                                format_double(reference_length),
                                format_double(ratio),
                                format_double(r.path_cost),
                                std::to_string(r.nodes),
                                std::to_string(r.iterations),
                                std::to_string(r.ptc_evaluations),
                                format_double(r.time_s),
                                format_double(r.cpu_time_s),
                                r.cpu_clock ? "cpu" : "wall",
                                format_double(r.setup_time_s)};
  for (double target : anytime_ratios()) {
    const auto t = time_to_reach(r.improvements, target * reference_length);
    f.push_back(t ? format_double(*t) : "");
  }
  f.push_back(r.error);
  std::string improvements, path;
  for (const auto& e : r.improvements)
    improvements += (improvements.empty() ? "" : ";") + format_double(e.time_s) + ":" +
                    format_double(e.cost) + ":" + std::to_string(e.iteration);
  for (const auto& p : r.path)
    path += (path.empty() ? "" : ";") + format_double(p.x) + " " + format_double(p.y) + " " +
            format_double(p.heading);
  f.push_back(improvements);
  f.push_back(path);
  f.push_back(format_double(r.solve_setup_s));
  std::string row;
  for (size_t i = 0; i < f.size(); ++i) row += (i ? "," : "") + csv_escape(f[i]);
  return row + "\n";
}

std::vector<RunResult> parse_csv(const std::string& text, const std::string& source) {
  std::vector<RunResult> results;
  const auto& columns = csv_columns();
  for (const auto& [line, fields] : csv_records(text, source)) {
    const auto where = source + ":" + std::to_string(line) + ": ";
    if (fields.size() == 1 && fields[0].empty()) continue;  // blank line
    if (fields.size() != columns.size())
      throw ArgumentError(where + "expected " + std::to_string(columns.size()) + " fields, found " +
                          std::to_string(fields.size()));
    if (fields == columns) continue;  // a header, possibly of a concatenated shard file
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < columns.size(); ++i) row[columns[i]] = fields[i];
    RunResult r;
    try {
      r.scene = row["scene"];
      r.planner = row["planner"];
      r.seed = parse_seed(row["seed"], "seed");
      r.iteration_limit = static_cast<unsigned>(
          parse_unsigned(row["iteration_limit"], "iteration_limit", 0, std::numeric_limits<unsigned>::max()));
      r.time_limit_s = row["time_limit_s"].empty() ? 0.0 : parse_double_field(row["time_limit_s"]);
      r.solved = row["solved"] == "1";
      r.exact = row["exact"] == "1";
      r.status = row["status"];
      r.path_length = parse_double_field(row["path_length"]);
      r.path_cost = parse_double_field(row["path_cost"]);
      r.reference_length = parse_double_field(row["reference_length"]);
      r.nodes = parse_unsigned(row["nodes"], "nodes", 0, std::numeric_limits<std::uint64_t>::max());
      r.iterations =
          parse_unsigned(row["iterations"], "iterations", 0, std::numeric_limits<std::uint64_t>::max());
      r.ptc_evaluations = parse_unsigned(row["ptc_evaluations"], "ptc_evaluations", 0,
                                         std::numeric_limits<std::uint64_t>::max());
      r.time_s = parse_double_field(row["time_s"]);
      r.cpu_time_s = parse_double_field(row["cpu_time_s"]);
      if (row["clock"] != "cpu" && row["clock"] != "wall")
        throw std::invalid_argument("clock is not cpu or wall");
      r.cpu_clock = row["clock"] == "cpu";
      r.setup_time_s = parse_double_field(row["setup_time_s"]);
      r.solve_setup_s = parse_double_field(row["solve_setup_s"]);
      r.error = row["error"];
      std::istringstream improvements(row["improvements"]);
      for (std::string item; std::getline(improvements, item, ';');) {
        const auto colon = item.find(':');
        if (colon == std::string::npos) throw std::invalid_argument("improvement without ':': " + item);
        const auto second = item.find(':', colon + 1);  // "t:cost" or "t:cost:iteration"
        SolutionEvent event{parse_double_field(item.substr(0, colon)),
                            parse_double_field(item.substr(colon + 1, second - colon - 1))};
        if (second != std::string::npos)
          event.iteration = parse_unsigned(item.substr(second + 1), "improvement iteration", 0,
                                           std::numeric_limits<std::uint64_t>::max());
        r.improvements.push_back(event);
      }
      std::istringstream path(row["path"]);
      for (std::string item; std::getline(path, item, ';');) {
        std::istringstream xyz(item);
        std::string x, y, heading;
        if (!(xyz >> x >> y >> heading))
          throw std::invalid_argument("waypoint is not 'x y heading': " + item);
        r.path.push_back({parse_double_field(x), parse_double_field(y), parse_double_field(heading)});
      }
    } catch (const std::exception& e) {
      throw ArgumentError(where + e.what());
    }
    results.push_back(std::move(r));
  }
  return results;
}

double goal_region_optimum(double reference_length_to_goal, double goal_tolerance) {
  return std::max(0.0, reference_length_to_goal - goal_tolerance);
}

std::string run_result_json(const RunResult& r, bool include_tree, int indent) {
  using json = nlohmann::ordered_json;
  const auto number = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json path = json::array(), headings = json::array(), improvements = json::array();
  for (const auto& p : r.path) {
    path.push_back({p.x, p.y});
    headings.push_back(p.heading);
  }
  for (const auto& e : r.improvements) improvements.push_back({e.time_s, e.cost, e.iteration});
  json time_to_ratio = json::object();
  for (double ratio : anytime_ratios()) {
    char key[16];
    std::snprintf(key, sizeof key, "%.2f", ratio);
    const auto t = std::isfinite(r.reference_length)
                       ? time_to_reach(r.improvements, ratio * r.reference_length)
                       : std::nullopt;
    time_to_ratio[key] = t ? json(*t) : json(nullptr);
  }
  json settings = json::object();
  for (const auto& [name, value] : r.settings) settings[name] = value;
  const double ratio =
      r.exact ? r.path_length / r.reference_length : std::numeric_limits<double>::quiet_NaN();
  json doc = {{"schema", "amrrt.plan_result/1"},
              {"scene", r.scene},
              {"planner", r.planner},
              {"seed", r.seed},
              {"iteration_limit", r.iteration_limit},
              {"time_limit_s", r.time_limit_s},
              {"solved", r.solved},
              {"exact", r.exact},
              {"status", r.status},
              {"error", r.error},
              {"path", path},
              {"path_headings", headings},
              {"path_length", number(r.path_length)},
              {"path_cost", number(r.path_cost)},
              {"reference_length", number(r.reference_length)},
              {"length_ratio", number(ratio)},
              {"nodes", r.nodes},
              {"iterations", r.iterations},
              {"ptc_evaluations", r.ptc_evaluations},
              {"time_s", r.time_s},
              {"cpu_time_s", r.cpu_time_s},
              {"clock", r.cpu_clock ? "cpu" : "wall"},
              {"setup_time_s", r.setup_time_s},
              {"solve_setup_s", number(r.solve_setup_s)},
              {"improvements", improvements},
              {"time_to_ratio", time_to_ratio},
              {"settings", settings}};
  if (include_tree) {
    json tree = json::array();
    for (const auto& [a, b] : r.tree) tree.push_back({a.x(), a.y(), b.x(), b.y()});
    doc["tree"] = std::move(tree);
  }
  return doc.dump(indent);
}

RunResult parse_run_result_json(const std::string& text, const std::string& source) {
  using nlohmann::json;
  try {
    const json doc = json::parse(text);
    const auto number = [](const json& v) {
      return v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>();
    };
    RunResult r;
    r.scene = doc.at("scene").get<std::string>();
    r.planner = doc.at("planner").get<std::string>();
    r.seed = doc.at("seed").get<std::uint32_t>();
    r.iteration_limit = doc.at("iteration_limit").get<unsigned>();
    r.time_limit_s = doc.at("time_limit_s").get<double>();
    r.solved = doc.at("solved").get<bool>();
    r.exact = doc.at("exact").get<bool>();
    r.status = doc.at("status").get<std::string>();
    r.error = doc.at("error").get<std::string>();
    const auto& path = doc.at("path");
    const auto& headings = doc.at("path_headings");
    for (size_t i = 0; i < path.size(); ++i)
      r.path.push_back(
          {path.at(i).at(0).get<double>(), path.at(i).at(1).get<double>(), headings.at(i).get<double>()});
    r.path_length = number(doc.at("path_length"));
    r.path_cost = number(doc.at("path_cost"));
    r.reference_length = number(doc.at("reference_length"));
    r.nodes = doc.at("nodes").get<std::size_t>();
    r.iterations = doc.at("iterations").get<std::uint64_t>();
    r.ptc_evaluations = doc.at("ptc_evaluations").get<std::uint64_t>();
    r.time_s = doc.at("time_s").get<double>();
    r.cpu_time_s = doc.at("cpu_time_s").get<double>();
    r.cpu_clock = doc.at("clock").get<std::string>() == "cpu";
    r.setup_time_s = doc.at("setup_time_s").get<double>();
    if (doc.contains("solve_setup_s")) r.solve_setup_s = number(doc.at("solve_setup_s"));
    for (const auto& e : doc.at("improvements"))
      r.improvements.push_back(
          {e.at(0).get<double>(), e.at(1).get<double>(), e.size() > 2 ? e.at(2).get<std::uint64_t>() : 0});
    for (const auto& [name, value] : doc.at("settings").items())
      r.settings.emplace_back(name, value.get<std::string>());
    if (doc.contains("tree"))
      for (const auto& e : doc.at("tree"))
        r.tree.emplace_back(Vec2(e.at(0).get<double>(), e.at(1).get<double>()),
                            Vec2(e.at(2).get<double>(), e.at(3).get<double>()));
    return r;
  } catch (const json::exception& e) {
    throw ArgumentError(source + ": malformed run result: " + e.what());
  }
}

}  // namespace amrrt::apps
