#pragma once
/// @file
/// The one exception type for bad input files: it names the file, the field (a dotted path
/// such as `obstacles[2].radius`), the line where the parser knows it, and what is wrong.

#include <stdexcept>
#include <string>

namespace amrrt {

/// Thrown by every loader for malformed input. what() reads
/// "FILE:LINE: field 'FIELD': MESSAGE" (":LINE" omitted when unknown, "field ..." omitted
/// when the problem concerns the whole file).
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string field, int line, std::string message)
      : std::runtime_error(format(file, field, line, message)),
        file_(std::move(file)),
        field_(std::move(field)),
        line_(line),
        message_(std::move(message)) {}

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  int line() const { return line_; }  ///< 1-based; 0 when unknown
  const std::string& message() const { return message_; }

 private:
  static std::string format(const std::string& file, const std::string& field, int line,
                            const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += ": ";
    if (!field.empty()) s += "field '" + field + "': ";
    return s + message;
  }
  std::string file_, field_;
  int line_;
  std::string message_;
};

}  // namespace amrrt
