#include "viewer/ab/ab_compare.h"

#include <algorithm>

#include "viewer/display/window.h"

namespace paprsek::viewer {

std::string settingsDifferences(const RenderSettings& a, const RenderSettings& b, bool ofB) {
  const std::vector<SettingField> fa = describe(a), fb = describe(b);
  std::string out;
  for (size_t i = 0; i < fa.size() && i < fb.size(); ++i)
    if (fa[i].value != fb[i].value)
      (out += out.empty() ? "" : " ") += fa[i].key + "=" + (ofB ? fb[i].value : fa[i].value);
  return out.empty() ? "same settings" : out;
}

bool AbCompare::pending(const RenderSettings& a) const {
  return on_ && (!session_ || !(abSettingsFor(wanted_, a) == active_));
}

// --- On, off and the settings ------------------------------------------------------------------

void AbCompare::turnOn(const SessionStats& a, const RenderSettings& aSettings) {
  // The rate of the single render before: what A/B's total rate is compared with.
  feedback_.log("ab on epoch=" + std::to_string(a.epoch) + " single_seconds=" +
                fmt("%.3f", a.seconds) + " single_cpu_seconds=" + fmt("%.3f", a.cpuSeconds) +
                " single_samples=" + std::to_string(a.samples) + " single_samples_per_s=" +
                fmt("%.0f", a.seconds > 0 ? double(a.samples) / a.seconds : 0.0));
  on_ = true;
  for (ConvergenceLog& l : estimated_) l.clear();
  error_.curve.clear();
  feedback_.status(
      "A/B on: B = " + settingsDifferences(aSettings, abSettingsFor(wanted_, aSettings), true),
      false);
}

void AbCompare::turnOff(const SideA& a) {
  feedback_.log("ab off" + statsFields(a));
  on_ = false;
  stop();
  feedback_.status("A/B off", false);
}

std::string AbCompare::set(const std::string& key, const std::string& value,
                           const RenderSettings& a) {
  if (const std::string p = abSettableProblem(key); !p.empty()) return p;
  RenderSettings s = wanted_;
  if (const std::string err = setField(s, key, value); !err.empty()) return err;
  if (const std::string err = validate(abSettingsFor(s, a)); !err.empty()) return "B: " + err;
  wanted_ = s;
  feedback_.redraw(1);
  return "";
}

std::string AbCompare::setSplit(double fraction) {
  if (!(fraction >= 0 && fraction <= 1))
    return "the divider position " + fmt("%g", fraction) + " is not in [0, 1]";
  split_ = fraction;
  return "";
}

bool AbCompare::swap(RenderSettings& a) {
  if (!on_) {
    feedback_.status("A/B is off: B (or ab on) first", true);
    return false;
  }
  const RenderSettings b = abSettingsFor(wanted_, a);
  if (const std::string err = validate(b); !err.empty()) {
    feedback_.status("B: " + err, true);
    return false;
  }
  wanted_ = a;
  a = b;
  feedback_.redraw(1);
  return true;
}

void AbCompare::presetB(const RenderSettings& b) {
  wanted_ = b;
  split_ = 0.5;
}

// --- B's session -------------------------------------------------------------------------------

void AbCompare::restart(const SideA& a, const AbStart& s) {
  active_ = abSettingsFor(wanted_, a.restart.settings());
  try {
    if (session_)
      session_->restart(active_, a.restart.camera());
    else
      start(a, s);
  } catch (const std::bad_alloc&) {
    stop();
    on_ = false;
    feedback_.status("A/B off: not enough memory for B's film", true);
  }
  if (slicer_) slicer_->restarted();
  error_.valid = false;
  for (RelMseEstimate& e : estimate_) e = {};
}

void AbCompare::start(const SideA& a, const AbStart& s) {
  session_ = std::make_unique<RenderSession>(s.scene, active_, a.restart.camera());
  session_->enableLayers(a.session->filmLayers());
  session_->setPreview(s.previewBlock);
  session_->setPaused(true);  // until the scheduler gives it its turn
  session_->setProgressCallback([](const SessionStats&) { Window::wake(); });
  session_->setWorkerNice(s.workerNice);  // as A's
  session_->setLearnedFactorImage(factorImage_);
  session_->setGuideShareImage(shareImage_);
  session_->start();
  image_.clear();
  // Equal time from here on: the slicer keeps one of the two unpaused (ab_split.h).
  slicer_ = std::make_unique<AbTimeSlicer>(*a.session, *session_);
  slicer_->setPaused(s.paused);
}

void AbCompare::stop() {
  if (!session_) return;
  slicer_.reset();  // leaves both paused
  session_->stop();
  session_.reset();
  image_.clear();
}

bool AbCompare::setPaused(bool paused) {
  if (!slicer_) return false;
  slicer_->setPaused(paused);
  return true;
}

void AbCompare::enableLayers(unsigned layers) {
  if (session_) session_->enableLayers(layers);
}

// --- Images ------------------------------------------------------------------------------------

// Both sides at once, at the refresh cadence of one render of their summed time: each side
// refetching on its own clock composed, uploaded and drew up to twice the frames of a single
// render (70 against 28 in 6.5 s), and under software GL those frames took the workers' CPU
// (A/B rendered 0.86-0.89 of a single render's samples/s on an idle 2-core machine).
AbFetch AbCompare::decide(const ShownImage& a, const SessionStats& sa, double now) const {
  const SessionStats sb = session_->stats();
  const double seconds = sa.seconds + sb.seconds;
  AbFetch f{a.decide(sa, now, seconds), image_.decide(sb, now, seconds),
            !(sa.finished && sb.finished)};
  if (f.a == Fetch::None && f.b == Fetch::None) return f;
  // One side's turn (or first image): the other comes along if it has new samples.
  if (f.a == Fetch::None && a.hasNewSamples(sa)) f.a = Fetch::Film;
  if (f.b == Fetch::None && image_.hasNewSamples(sb)) f.b = Fetch::Film;
  return f;
}

bool AbCompare::fetch(Fetch what, View view, double now) {
  return accept(what, image_.fetch(*session_, what, view), now);
}

bool AbCompare::accept(Fetch what, SessionCapture& cap, double now) {
  if (!image_.accept(what, cap, now)) return false;
  if (what == Fetch::Film) measure(AbSide::B, image_.film(), cap);
  return true;
}

void AbCompare::showSnapshot(SessionCapture& cap, const FilmSnapshot& copy, double now) {
  if (!accept(Fetch::Film, cap, now)) image_.show(copy);
}

// A side's error over its own rendering time: the film's estimate of itself (always), and for
// B the metrics against the reference while its view is the reference's (A's are the
// Reference tab's).
void AbCompare::measure(AbSide side, const FilmSnapshot& film, const SessionCapture& cap) {
  const int i = int(side);
  const double t = abSeconds(cap.stats);
  if (!film.variance.empty()) {
    estimate_[i] = estimateRelMse(film);
    if (estimate_[i].valid()) {
      ErrorMetrics m;
      m.relMse = estimate_[i].relMse();
      estimated_[i].add(cap.stats.epoch, t, cap.stats.spp, m);
    }
  }
  if (side == AbSide::B) reference_.measure(error_, film, cap, t);
}

void AbCompare::makeView(View view, const std::vector<vec3>* reference) {
  image_.makeView(view, reference);
}

const ViewImage* AbCompare::compose(const ViewImage& a) {
  return composeSplit(a, image_.view(), dividerColumn(split_, a.width), splitImage_) ? &splitImage_
                                                                                     : nullptr;
}

void AbCompare::referenceChanged() {
  image_.invalidate();
  error_.curve.clear();
}

// --- Snapshot and statistics -------------------------------------------------------------------

// The PNG is the split as the screen shows it, the divider a white column.
void AbCompare::finishSnapshot(SnapshotJob& job, const SessionStats& a,
                               const SessionStats& b) const {
  const int column = dividerColumn(split_, job.pngWidth);
  if (column > 0 && column < job.pngWidth)
    for (int y = 0; y < job.pngHeight; ++y)
      std::fill_n(job.pngRgb.begin() + (ptrdiff_t(y) * job.pngWidth + column) * 3, 3, 255);
  const auto fields = [&](Metadata& m, AbSide side, const SessionStats& st,
                          const std::string& other) {
    m.emplace_back("paprsek.ab.side", side == AbSide::A ? "A" : "B");
    m.emplace_back("paprsek.ab.seconds", fmt("%.6g", abSeconds(st)));
    m.emplace_back("paprsek.ab.split", fmt("%.6g", split_));
    m.emplace_back("paprsek.ab.other", other);
    m.emplace_back("paprsek.ab.png", job.pngPath);
    if (estimate_[int(side)].valid())
      m.emplace_back("paprsek.ab.estimated_relmse", fmt("%.9g", estimate_[int(side)].relMse()));
  };
  fields(job.metadata, AbSide::A, a, job.exrPathB);
  fields(job.metadataB, AbSide::B, b, job.exrPath);
}

// Each side's rendering time (what the scheduler balances), wall-clock time, spp, samples,
// rates and errors.
std::string AbCompare::statsFields(const SideA& side) const {
  if (!active()) return "";
  const SessionStats a = side.session->stats(), b = session_->stats();
  const double ta = abSeconds(a), tb = abSeconds(b);
  const double wall = a.seconds + b.seconds;
  std::string out = " ab=1 ab_a_seconds=" + fmt("%.4f", ta) + " ab_b_seconds=" + fmt("%.4f", tb) +
                    " ab_time_ratio=" + fmt("%.4f", tb > 0 ? ta / tb : 0.0) +
                    " ab_a_wall_seconds=" + fmt("%.4f", a.seconds) +
                    " ab_b_wall_seconds=" + fmt("%.4f", b.seconds) +
                    " ab_a_spp=" + std::to_string(a.spp) + " ab_b_spp=" + std::to_string(b.spp) +
                    " ab_a_samples=" + std::to_string(a.samples) +
                    " ab_b_samples=" + std::to_string(b.samples) +
                    " ab_a_samples_per_s=" + fmt("%.0f", ta > 0 ? double(a.samples) / ta : 0.0) +
                    " ab_b_samples_per_s=" + fmt("%.0f", tb > 0 ? double(b.samples) / tb : 0.0) +
                    " ab_total_samples_per_s=" +
                    fmt("%.0f", wall > 0 ? double(a.samples + b.samples) / wall : 0.0) +
                    " ab_switches=" + std::to_string(slicer_ ? slicer_->switches() : 0) +
                    " ab_b_direct=" + name(active_.direct);
  for (int i = 0; i < 2; ++i)
    if (estimate_[i].valid())
      out += std::string(i ? " ab_b" : " ab_a") +
             "_estimated_relmse=" + fmt("%.6g", estimate_[i].relMse());
  if (side.error.valid) out += " ab_a_relmse=" + fmt("%.6g", side.error.metrics.relMse);
  if (error_.valid) out += " ab_b_relmse=" + fmt("%.6g", error_.metrics.relMse);
  return out;
}

std::string AbCompare::restartFields() const {
  if (!active()) return "";
  return " b_epoch=" + std::to_string(session_->stats().epoch) +
         " b_direct=" + name(active_.direct);
}

}  // namespace paprsek::viewer
