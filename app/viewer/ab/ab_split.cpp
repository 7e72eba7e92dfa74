#include "viewer/ab/ab_split.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace paprsek::viewer {

double abSeconds(const SessionStats& st) {
  return st.cpuSeconds / double(std::max(st.threads, 1));
}

double AbScheduler::slice(double aSeconds, double bSeconds) const {
  return std::clamp(fraction_ * std::min(aSeconds, bSeconds), minSlice_, maxSlice_);
}

bool abDone(const SessionStats& self, const SessionStats& other) {
  return self.finished || (other.finished && abSeconds(self) >= abSeconds(other));
}

AbSide AbScheduler::decide(double aSeconds, double bSeconds, bool aRunnable, bool bRunnable) {
  const double lead = slice(aSeconds, bSeconds);
  AbSide next;
  if (!aRunnable && !bRunnable)
    next = AbSide::None;
  else if (!bRunnable)
    next = AbSide::A;
  else if (!aRunnable)
    next = AbSide::B;
  else if (running_ == AbSide::A)
    next = aSeconds - bSeconds > lead ? AbSide::B : AbSide::A;
  else if (running_ == AbSide::B)
    next = bSeconds - aSeconds > lead ? AbSide::A : AbSide::B;
  else
    next = bSeconds < aSeconds ? AbSide::B : AbSide::A;
  if (next != running_ && next != AbSide::None && running_ != AbSide::None) ++switches_;
  running_ = next;
  return next;
}

AbTimeSlicer::AbTimeSlicer(RenderSession& a, RenderSession& b, double maxSlice, double poll)
    : a_(a), b_(b), maxSlice_(maxSlice), poll_(poll), scheduler_(maxSlice) {
  thread_ = std::thread([this] { run(); });
}

AbTimeSlicer::~AbTimeSlicer() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
  a_.setPaused(true);
  b_.setPaused(true);
}

void AbTimeSlicer::setPaused(bool paused) {
  std::lock_guard lock(mutex_);
  paused_ = paused;
  force_ = true;
  stepLocked();
}

void AbTimeSlicer::restarted() {
  std::lock_guard lock(mutex_);
  scheduler_.reset();
  force_ = true;
  stepLocked();
}

uint64_t AbTimeSlicer::switches() const {
  std::lock_guard lock(mutex_);
  return scheduler_.switches();
}

AbSide AbTimeSlicer::running() const {
  std::lock_guard lock(mutex_);
  return applied_;
}

void AbTimeSlicer::stepLocked() {
  const SessionStats a = a_.stats(), b = b_.stats();
  const AbSide side = scheduler_.decide(abSeconds(a), abSeconds(b), !paused_ && !abDone(a, b),
                                        !paused_ && !abDone(b, a));
  if (side == applied_ && !force_) return;
  if (side != AbSide::A) a_.setPaused(true);
  if (side != AbSide::B) b_.setPaused(true);
  if (side == AbSide::A) a_.setPaused(false);
  if (side == AbSide::B) b_.setPaused(false);
  applied_ = side;
  force_ = false;
}

void AbTimeSlicer::run() {
  std::unique_lock lock(mutex_);
  while (!quit_) {
    stepLocked();
    wake_.wait_for(lock, std::chrono::duration<double>(poll_), [&] { return quit_; });
  }
}

int dividerColumn(double fraction, int width) {
  if (width <= 0) return 0;
  const double f = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.5;
  return std::clamp(int(std::lround(f * double(width))), 0, width);
}

double dividerFraction(double cursorX, double rectX, double rectW) {
  if (!(rectW > 0)) return 0.5;
  return std::clamp((cursorX - rectX) / rectW, 0.0, 1.0);
}

bool nearDivider(double cursorX, double rectX, double rectW, double fraction, double tolerance) {
  if (!(rectW > 0)) return false;
  return std::abs(cursorX - (rectX + std::clamp(fraction, 0.0, 1.0) * rectW)) <= tolerance;
}

bool composeSplit(const ViewImage& a, const ViewImage& b, int column, ViewImage& out) {
  if (a.pixels.empty() || a.pixels.size() != size_t(a.width) * size_t(a.height)) {
    out.pixels.clear();
    out.width = out.height = 0;
    return false;
  }
  const int w = a.width, h = a.height;
  const int c = std::clamp(column, 0, w);
  const bool haveB = b.width == w && b.height == h && b.encoding == a.encoding &&
                     b.pixels.size() == a.pixels.size();
  out.width = w;
  out.height = h;
  out.encoding = a.encoding;
  out.pixels.resize(a.pixels.size());
  for (int y = 0; y < h; ++y) {
    const size_t row = size_t(y) * size_t(w);
    std::copy(a.pixels.begin() + ptrdiff_t(row), a.pixels.begin() + ptrdiff_t(row + size_t(c)),
              out.pixels.begin() + ptrdiff_t(row));
    if (haveB)
      std::copy(b.pixels.begin() + ptrdiff_t(row + size_t(c)),
                b.pixels.begin() + ptrdiff_t(row + size_t(w)),
                out.pixels.begin() + ptrdiff_t(row + size_t(c)));
    else
      std::fill(out.pixels.begin() + ptrdiff_t(row + size_t(c)),
                out.pixels.begin() + ptrdiff_t(row + size_t(w)), vec3(0.f));
  }
  return true;
}

RenderSettings abSettingsFor(const RenderSettings& b, const RenderSettings& a) {
  RenderSettings s = b;
  s.width = a.width;
  s.height = a.height;
  return s;
}

std::string abSettableProblem(const std::string& key) {
  if (key == "width" || key == "height")
    return "B renders at A's resolution: '" + key + "' is set for both with set " + key;
  return "";
}

}  // namespace paprsek::viewer
