#include "viewer/feedback.h"

#include <chrono>
#include <cstdio>

namespace paprsek::viewer {

double nowSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string fmt(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

Feedback::Feedback(double maxFps, bool logging)
    : pacer_(maxFps), logging_(logging), startTime_(nowSeconds()) {}

void Feedback::status(const std::string& text, bool error) {
  status_ = text;
  statusError_ = error;
  if (error) std::fprintf(stderr, "paprsek: %s\n", text.c_str());
  pacer_.request(1);
}

void Feedback::log(const std::string& line) const {
  if (!logging_) return;
  std::printf("[viewer] t=%.3f %s\n", nowSeconds() - startTime_, line.c_str());
  std::fflush(stdout);
}

}  // namespace paprsek::viewer
