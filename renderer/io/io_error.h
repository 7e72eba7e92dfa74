// Errors of reading and writing images: name the file and the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace paprsek {

class IoError : public std::runtime_error {
 public:
  IoError(const std::string& path, const std::string& problem)
      : std::runtime_error(path + ": " + problem), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace paprsek
