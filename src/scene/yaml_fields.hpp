#pragma once
// Internal to the scene loaders: strict, path-aware access to YAML documents (every error is an
// InputError naming the file, the dotted field path and the 1-based line) and file reading.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "amrrt/scene/geometry.hpp"
#include "amrrt/scene/input_error.hpp"

namespace amrrt::detail {

/// Largest input read (maps, scenes, scenarios), bytes: a pipe need not end.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{256} << 20;

/// Reads a whole file as bytes. Returns an error description instead when it cannot, when it is a
/// device (/dev/zero never ends), or when it holds more than kMaxInputFileBytes.
inline std::optional<std::string> try_read_file(const std::string& path, std::string* contents) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return std::string("is a directory");
  if (std::filesystem::is_character_file(path, ec) || std::filesystem::is_block_file(path, ec))
    return std::string("is a device, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::string(std::strerror(errno));
  std::string data;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    data.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (data.size() > kMaxInputFileBytes) return std::string("larger than 256 MiB");
  }
  if (in.bad()) return std::string("read error");
  *contents = std::move(data);
  return std::nullopt;
}

/// Reads a whole file as bytes. @throws InputError naming `path` when it cannot be read.
inline std::string read_file_or_throw(const std::string& path) {
  std::string contents;
  if (auto error = try_read_file(path, &contents))
    throw InputError(path, "", 0, "cannot read file: " + *error);
  return contents;
}

/// `path` resolved against `base_dir` unless it is absolute or base_dir is empty.
inline std::string resolve_path(const std::string& base_dir, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || base_dir.empty()) return p.string();
  return (std::filesystem::path(base_dir) / p).string();
}

/// A node of the document with the field path that leads to it and its 1-based line.
struct YNode {
  YAML::Node node;
  std::string path;  ///< "" for the root, then "a.b[2].c"
  int line = 0;      ///< 1-based, 0 when unknown
};

/// Strict typed access to one YAML document. Records the line of every field it hands out so
/// that later semantic checks can point at the offending line.
class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& path, int line, const std::string& message) const {
    throw InputError(file_, path, line, message);
  }
  [[noreturn]] void fail(const YNode& at, const std::string& message) const {
    fail(at.path, at.line, message);
  }

  /// Parses the text, which must hold at most one document (an empty text gives a null root);
  /// YAML syntax errors become InputError at the parser's line. Runs in time linear in the text.
  YNode parse(const std::string& text) const {
    YAML::Node root;
    try {
      check_document_count(text);
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      fail("", e.mark.line >= 0 ? e.mark.line + 1 : 0, "invalid YAML: " + e.msg);
    }
    return {root, "", 1};
  }

  /// Checks that `map` is a mapping with plain-string keys, none repeated.
  void require_mapping(const YNode& map) const {
    if (!map.node.IsMap()) fail(map, "expected a mapping, got " + describe(map.node));
    std::map<std::string, int> seen;
    for (auto it = map.node.begin(); it != map.node.end(); ++it) {
      const int line = line_of(it->first, map.line);
      if (!it->first.IsScalar()) fail(map.path, line, "keys must be plain strings");
      const auto [previous, inserted] = seen.emplace(it->first.Scalar(), line);
      if (!inserted)
        fail(join(map.path, it->first.Scalar()), line,
             "duplicate key '" + it->first.Scalar() + "' (first given on line " +
                 std::to_string(previous->second) + ")");
    }
  }

  /// Checks that `map` is a mapping with plain-string keys, none repeated, all in `allowed`.
  void require_map(const YNode& map, std::initializer_list<const char*> allowed) const {
    require_mapping(map);
    for (auto it = map.node.begin(); it != map.node.end(); ++it) {
      const std::string key = it->first.Scalar();
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (known) continue;
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail(join(map.path, key), line_of(it->first, map.line),
           "unknown key '" + key + "' (allowed here: " + list + ")");
    }
  }

  /// The member `key` of a mapping already checked by require_map(), if present.
  std::optional<YNode> optional(const YNode& map, const std::string& key) const {
    for (auto it = map.node.begin(); it != map.node.end(); ++it) {
      if (it->first.Scalar() != key) continue;
      YNode child{it->second, join(map.path, key), line_of(it->first, map.line)};
      lines_[child.path] = child.line;
      return child;
    }
    return std::nullopt;
  }

  /// The member `key` of a mapping. @throws InputError when it is missing.
  YNode required(const YNode& map, const std::string& key) const {
    if (auto child = optional(map, key)) return *child;
    fail(join(map.path, key), map.line, "missing required field '" + key + "'");
  }

  /// The elements of a sequence, with paths "path[i]".
  std::vector<YNode> sequence(const YNode& seq) const {
    if (!seq.node.IsSequence()) fail(seq, "expected a sequence, got " + describe(seq.node));
    std::vector<YNode> elements;
    for (size_t i = 0; i < seq.node.size(); ++i) {
      YNode element{seq.node[i], seq.path + "[" + std::to_string(i) + "]", line_of(seq.node[i], seq.line)};
      lines_[element.path] = element.line;
      elements.push_back(element);
    }
    return elements;
  }

  /// A finite real number written as a plain (unquoted) YAML scalar.
  double number(const YNode& n) const {
    const std::string text = plain_scalar(n, "a number");
    double value = 0.0;
    try {
      value = n.node.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, "expected a number, got '" + text + "'");
    }
    if (!std::isfinite(value)) fail(n, "must be a finite number, got '" + text + "'");
    return value;
  }

  /// A finite number that is > 0.
  double positive(const YNode& n) const {
    const double value = number(n);
    if (!(value > 0.0)) fail(n, "must be > 0, got " + n.node.Scalar());
    return value;
  }

  /// An integer written as a plain scalar.
  long long integer(const YNode& n) const {
    const std::string text = plain_scalar(n, "an integer");
    try {
      return n.node.as<long long>();
    } catch (const YAML::Exception&) {
      fail(n, "expected an integer, got '" + text + "'");
    }
  }

  /// A boolean (true/false/yes/no/on/off) or, as ROS map files write it, 0 or 1.
  bool boolean(const YNode& n) const {
    const std::string text = plain_scalar(n, "a boolean");
    if (text == "0") return false;
    if (text == "1") return true;
    try {
      return n.node.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, "expected a boolean (true/false or 0/1), got '" + text + "'");
    }
  }

  /// Any scalar, quoted or not.
  std::string string(const YNode& n) const {
    if (!n.node.IsScalar()) fail(n, "expected a string, got " + describe(n.node));
    return n.node.Scalar();
  }

  /// A non-empty string.
  std::string nonempty_string(const YNode& n) const {
    std::string s = string(n);
    if (s.empty()) fail(n, "must not be empty");
    return s;
  }

  /// One of the given words.
  std::string choice(const YNode& n, std::initializer_list<const char*> options) const {
    const std::string s = string(n);
    std::string list;
    for (const char* o : options) {
      if (s == o) return s;
      list += std::string(list.empty() ? "" : ", ") + o;
    }
    fail(n, "unknown value '" + s + "' (expected one of: " + list + ")");
  }

  /// A sequence of exactly `count` finite numbers.
  std::vector<double> numbers(const YNode& n, size_t count) const {
    const std::vector<YNode> elements = sequence(n);
    if (elements.size() != count)
      fail(n, "expected a sequence of " + std::to_string(count) + " numbers, got " +
                  std::to_string(elements.size()) + " element(s)");
    std::vector<double> values;
    for (const YNode& e : elements) values.push_back(number(e));
    return values;
  }

  /// A point [x, y].
  Vec2 vec2(const YNode& n) const {
    const std::vector<double> v = numbers(n, 2);
    return {v[0], v[1]};
  }

  /// Line of the field at `path`, or of its nearest recorded ancestor; 0 when unknown.
  int line_of_path(std::string path) const {
    while (!path.empty()) {
      if (auto it = lines_.find(path); it != lines_.end()) return it->second;
      const size_t cut = path.find_last_of(".[");
      path = cut == std::string::npos ? std::string() : path.substr(0, cut);
    }
    return 0;
  }
  /// Records a line for a field that has no node of its own (for example one derived from another).
  void record_line(const std::string& path, int line) const { lines_[path] = line; }

 private:
  // Records where each document starts; the documents' content is read by YAML::Load.
  class DocumentStarts : public YAML::EventHandler {
   public:
    YAML::Mark start;
    void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                         YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                    YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  };

  // Fails unless `text` holds at most one document. yaml-cpp 0.7's LoadAll never returns when a token
  // that cannot start a node (`,`) stands where a document would begin: the parser reports an empty
  // document without consuming the token, forever (fixed upstream after 0.7). So the documents are
  // counted here with at most three parser calls, and a document that consumed nothing is a stray token.
  void check_document_count(const std::string& text) const {
    std::istringstream in(text);
    YAML::Parser parser(in);
    std::vector<YAML::Mark> starts;
    DocumentStarts handler;
    while (starts.size() < 3 && parser.HandleNextDocument(handler)) starts.push_back(handler.start);
    const auto stray = [&](const YAML::Mark& at) {
      const size_t pos = static_cast<size_t>(std::max(at.pos, 0));
      const std::string token = pos < text.size() ? text.substr(pos, 1) : std::string();
      fail("", at.line + 1,
           "invalid YAML: unexpected '" + token + "' at column " + std::to_string(at.column + 1) +
               " (it cannot start a value; a flow sequence needs [ ] and a flow mapping { })");
    };
    if (starts.size() >= 2 && starts[1].pos == starts[0].pos) stray(starts[0]);
    if (starts.size() == 3 && starts[2].pos == starts[1].pos) stray(starts[1]);
    if (starts.size() >= 2)
      fail("", starts[1].line + 1,
           "a second YAML document starts here, but one is expected (a sequence and a mapping mixed at the "
           "top level also read as two documents)");
  }

  static std::string join(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
  }
  static int line_of(const YAML::Node& n, int fallback) {
    const int line = n.Mark().line;
    return line >= 0 ? line + 1 : fallback;
  }
  static std::string describe(const YAML::Node& n) {
    switch (n.Type()) {
      case YAML::NodeType::Null:
        return "nothing (null)";
      case YAML::NodeType::Sequence:
        return "a sequence";
      case YAML::NodeType::Map:
        return "a mapping";
      case YAML::NodeType::Scalar:
        return "'" + n.Scalar() + "'";
      default:
        return "an undefined value";
    }
  }
  // The text of a plain scalar; a quoted scalar is a string to YAML, never a number or a boolean.
  std::string plain_scalar(const YNode& n, const std::string& expected) const {
    if (!n.node.IsScalar()) fail(n, "expected " + expected + ", got " + describe(n.node));
    if (n.node.Tag() != "?")
      fail(n, "expected " + expected + ", got the quoted string \"" + n.node.Scalar() + "\"");
    return n.node.Scalar();
  }

  std::string file_;
  mutable std::map<std::string, int> lines_;
};

}  // namespace amrrt::detail
