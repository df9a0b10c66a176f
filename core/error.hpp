// Errors for bad input: every message names the file and, where known, the line or row.
#pragma once

#include <stdexcept>
#include <string>

namespace threedro::core {

// Thrown by every reader on malformed, missing or inconsistent input. The CLI catches it,
// prints what() and exits non-zero; nothing is written after it is thrown.
class DataError : public std::runtime_error {
 public:
  explicit DataError(const std::string& what) : std::runtime_error(what) {}
  // "file:line: message" (line <= 0 leaves the line out).
  DataError(const std::string& file, long line, const std::string& message)
      : std::runtime_error(Format(file, line, message)) {}

  static std::string Format(const std::string& file, long line, const std::string& message) {
    return line > 0 ? file + ":" + std::to_string(line) + ": " + message : file + ": " + message;
  }
};

// Invalid configuration value or command-line usage.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace threedro::core
