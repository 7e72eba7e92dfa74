// The one error type of scene loading: names the file, the field (as a JSON path such as
// `materials[2].albedo`) and the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace paprsek {

class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, const std::string& field, const std::string& problem)
      : std::runtime_error(format(file, field, problem)),
        file_(file),
        field_(field),
        problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  static std::string format(const std::string& file, const std::string& field,
                            const std::string& problem) {
    std::string s = file;
    if (!field.empty()) s += ": " + field;
    return s + ": " + problem;
  }
  std::string file_, field_, problem_;
};

}  // namespace paprsek
