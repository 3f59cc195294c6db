// The error type for bad input: carries the file and line so main can print "file:line: what".
#pragma once

#include <stdexcept>
#include <string>

namespace shbake {

/// Thrown where input is read. `where` is "file" or "file:line"; what() is the full message.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, long line, const std::string& message)
      : std::runtime_error(format(file, line, message)) {}
  InputError(const std::string& file, const std::string& message) : InputError(file, 0, message) {}

 private:
  static std::string format(const std::string& file, long line, const std::string& message) {
    std::string s;
    s.append(file);
    if (line > 0) s.append(1, ':').append(std::to_string(line));
    if (!s.empty()) s.append(": ");
    return s.append(message);
  }
};

}  // namespace shbake
