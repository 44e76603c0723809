#pragma once
// Errors of the formats layer. Each carries the file, the object path inside it and what is wrong,
// so that a main can print one line: "FILE: /path/in/file: problem".
#include <stdexcept>
#include <string>

namespace grancorr::formats {

class FormatError : public std::runtime_error {
 public:
  FormatError(std::string file, std::string object, const std::string& problem)
      : std::runtime_error(compose(file, object, problem)), file_(std::move(file)), object_(std::move(object)) {}

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] const std::string& object() const noexcept { return object_; }

 private:
  static std::string compose(const std::string& file, const std::string& object, const std::string& problem) {
    std::string s = file;
    if (!object.empty()) s += ": " + object;
    return s + ": " + problem;
  }
  std::string file_;
  std::string object_;
};

}  // namespace grancorr::formats
