#pragma once
// core: one error type for bad input: it names the file, the line, the key and what was expected.
#include <stdexcept>
#include <string>

namespace crushlab {

class InputError : public std::runtime_error {
 public:
  // line: 1-based, or 0 when unknown (a --set override, a missing file).
  InputError(std::string file, int line, std::string key, std::string expected);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string expected_;
};

}  // namespace crushlab
