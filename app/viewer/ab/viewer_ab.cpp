// The A/B split at equal time (viewer/ab_split.h): B's session beside A's, the time slicing
// between them, B's images and metrics, the split snapshot, and the A/B tab and overlay.
#include <algorithm>
#include <cstdio>
#include <ctime>

#include "imgui.h"
#include "metrics/error_metrics.h"
#include "viewer/ui/convergence_plot.h"
#include "viewer/viewer_app.h"

namespace paprsek::viewer {
namespace {

constexpr ImU32 kColourA = IM_COL32(90, 190, 255, 255);
constexpr ImU32 kColourB = IM_COL32(255, 140, 70, 255);

// The fields in which B differs from A ("direct=light max-depth=8"), or "same settings".
std::string differences(const RenderSettings& a, const RenderSettings& b, bool ofB) {
  const std::vector<SettingField> fa = describe(a), fb = describe(b);
  std::string out;
  for (size_t i = 0; i < fa.size() && i < fb.size(); ++i)
    if (fa[i].value != fb[i].value)
      (out += out.empty() ? "" : " ") += fa[i].key + "=" + (ofB ? fb[i].value : fa[i].value);
  return out.empty() ? "same settings" : out;
}

}  // namespace

bool ViewerApp::abPending() const {
  return abOn_ && (!b_.session || !(abSettingsFor(b_.wanted, restart_.settings()) == b_.active));
}

void ViewerApp::startB() {
  b_.session = std::make_unique<RenderSession>(scene_.scene, b_.active, restart_.camera());
  b_.session->enableLayers(session_->filmLayers());
  b_.session->setPreview(previewBlock_);
  b_.session->setPaused(true);  // until the scheduler gives it its turn
  b_.session->setProgressCallback([](const SessionStats&) { Window::wake(); });
  b_.session->setWorkerNice(options_.workerNice);  // as A's (installScene)
  b_.session->start();
  b_.image.clear();
  // Equal time from here on: the slicer keeps one of the two unpaused (ab_split.h).
  slicer_ = std::make_unique<AbTimeSlicer>(*session_, *b_.session);
  slicer_->setPaused(userPaused_);
}

void ViewerApp::stopB() {
  if (!b_.session) return;
  slicer_.reset();  // leaves both paused: applyPause() resumes A
  b_.session->stop();
  b_.session.reset();
  b_.image.clear();
}

// --- Script and keys ----------------------------------------------------------------------------

std::string ViewerApp::ab(bool on) {
  if (on == abOn_) return "";
  if (!session_) return "no scene is loaded";
  const SessionStats a = session_->stats();
  if (on) {
    // The rate of the single render before: what A/B's total rate is compared with.
    log("ab on epoch=" + std::to_string(a.epoch) + " single_seconds=" + fmt("%.3f", a.seconds) +
        " single_cpu_seconds=" + fmt("%.3f", a.cpuSeconds) +
        " single_samples=" + std::to_string(a.samples) + " single_samples_per_s=" +
        fmt("%.0f", a.seconds > 0 ? double(a.samples) / a.seconds : 0.0));
    abOn_ = true;  // applyRestart starts B and restarts A, so that both start together
    selectAbTab_ = true;
    reference_.clearCurve();
    for (ConvergenceLog& l : abEstimated_) l.clear();
    b_.error.curve.clear();
    setStatus("A/B on: B = " + differences(restart_.settings(),
                                           abSettingsFor(b_.wanted, restart_.settings()), true),
              false);
  } else {
    log("ab off" + abStatsFields());
    abOn_ = false;
    stopB();
    reference_.clearCurve();  // its time axis was A's share
    applyPause();
    a_.invalidate();  // A alone fills the image again
    setStatus("A/B off", false);
  }
  feedback_.redraw(2);
  return "";
}

std::string ViewerApp::abSet(const std::string& key, const std::string& value) {
  if (const std::string p = abSettableProblem(key); !p.empty()) return p;
  RenderSettings s = b_.wanted;
  if (const std::string err = setField(s, key, value); !err.empty()) return err;
  if (const std::string err = validate(abSettingsFor(s, restart_.settings())); !err.empty())
    return "B: " + err;
  b_.wanted = s;
  feedback_.redraw(1);
  return "";
}

std::string ViewerApp::abSplit(double fraction) {
  if (!(fraction >= 0 && fraction <= 1))
    return "the divider position " + fmt("%g", fraction) + " is not in [0, 1]";
  abSplit_ = fraction;
  if (abActive()) composeAndUpload();
  feedback_.redraw(1);
  return "";
}

void ViewerApp::swapAb() {
  if (!abOn_) {
    setStatus("A/B is off: B (or ab on) first", true);
    return;
  }
  const RenderSettings a = restart_.settings();
  const RenderSettings b = abSettingsFor(b_.wanted, a);
  if (const std::string err = validate(b); !err.empty()) {
    setStatus("B: " + err, true);
    return;
  }
  restart_.setSettings(b);
  b_.wanted = a;
  feedback_.redraw(1);
}

SessionStats ViewerApp::abStats(AbSide side) {
  if (side == AbSide::A) return stats();
  if (!abActive()) return SessionStats{};
  SessionStats st = b_.session->stats();
  st.paused = userPaused_;
  st.finished = abDone(st, session_->stats());
  return st;
}

int ViewerApp::abShownSpp(AbSide side) {
  if (!abActive() || abPending()) return -1;
  if (side == AbSide::A) return shownSpp();
  return b_.image.drawnSpp(b_.session->stats().epoch);
}

std::string ViewerApp::abRenderedSetting(const std::string& key) {
  if (!abActive()) return "";
  for (const SettingField& f : describe(b_.session->settings()))
    if (f.key == key) return f.value;
  return "";
}

// --- Images -------------------------------------------------------------------------------------

// Both sides at once, at the refresh cadence of one render of their summed time: each side
// refetching on its own clock composed, uploaded and drew up to twice the frames of a single
// render (70 against 28 in 6.5 s), and under software GL those frames took the workers' CPU
// (A/B rendered 0.86-0.89 of a single render's samples/s on an idle 2-core machine).
void ViewerApp::updateImagesAb(double now) {
  const SessionStats sa = session_->stats(), sb = b_.session->stats();
  const double seconds = sa.seconds + sb.seconds;
  Fetch wa = a_.decide(sa, now, seconds), wb = b_.image.decide(sb, now, seconds);
  if (wa == Fetch::None && wb == Fetch::None)
    return keepStatsFresh(!(sa.finished && sb.finished), now);
  // One side's turn (or first image): the other comes along if it has new samples.
  if (wa == Fetch::None && a_.hasNewSamples(sa)) wa = Fetch::Film;
  if (wb == Fetch::None && b_.image.hasNewSamples(sb)) wb = Fetch::Film;
  bool a = false, b = false;
  if (wa != Fetch::None) a = acceptCapture(wa, a_.fetch(*session_, wa, view_), now, false);
  if (wb != Fetch::None) b = acceptCaptureB(wb, b_.image.fetch(*b_.session, wb, view_), now, false);
  if (!a && !b) return;
  uploadView(a, b);
  feedback_.redraw(1);
}

bool ViewerApp::acceptCaptureB(Fetch what, SessionCapture& cap, double now, bool upload) {
  if (!b_.image.accept(what, cap, now)) return false;
  if (what == Fetch::Film) measureAb(AbSide::B, cap);
  if (!upload) return true;
  uploadView(false, true);
  feedback_.redraw(1);
  return true;
}

// A side's error over its own rendering time: the film's estimate of itself (always), and for
// B the metrics against the reference while its view is the reference's (A's are the
// Reference tab's, computed in acceptCapture).
void ViewerApp::measureAb(AbSide side, const SessionCapture& cap) {
  const int i = int(side);
  const FilmSnapshot& film = side == AbSide::A ? a_.film() : b_.image.film();
  const double t = abSeconds(cap.stats);
  if (!film.variance.empty()) {
    abEstimate_[i] = estimateRelMse(film);
    if (abEstimate_[i].valid()) {
      ErrorMetrics m;
      m.relMse = abEstimate_[i].relMse();
      abEstimated_[i].add(cap.stats.epoch, t, cap.stats.spp, m);
    }
  }
  if (side == AbSide::B) reference_.measure(b_.error, film, cap, t);
}

void ViewerApp::composeAndUpload() {
  if (composeSplit(a_.view(), b_.image.view(), dividerColumn(abSplit_, a_.view().width),
                   splitImage_))
    screen_->display().upload(splitImage_);
}

// --- Snapshot -----------------------------------------------------------------------------------

// Both films (an EXR each, named after their side and settings) and one PNG of the split as
// the screen shows it, the divider a white column.
void ViewerApp::snapshotAb() {
  SessionCapture ca = session_->capture(CaptureSource::Film, kLayerAll);
  SessionCapture cb = b_.session->capture(CaptureSource::Film, kLayerAll);
  if (ca.stats.spp == 0 || cb.stats.spp == 0) {
    setStatus("nothing to save yet: A and B each need a complete full-resolution pass", true);
    log("snapshot-error what=\"no full-resolution pass of both A/B sides yet\"");
    return;
  }
  SnapshotJob job;
  job.film = ca.image;
  job.filmB = cb.image;
  const SessionCapture metaA{ca.stats, ca.settings, ca.camera, {}};
  const SessionCapture metaB{cb.stats, cb.settings, cb.camera, {}};
  const double now = nowSeconds();
  // Show exactly what is saved.
  if (!acceptCapture(Fetch::Film, ca, now, false)) a_.show(job.film);
  if (!acceptCaptureB(Fetch::Film, cb, now, false)) b_.image.show(job.filmB);
  uploadView();
  feedback_.redraw(1);
  job.pngRgb = screen_->display().renderRgb8(screen_->params());
  job.pngWidth = screen_->display().width();
  job.pngHeight = screen_->display().height();
  const int column = dividerColumn(abSplit_, job.pngWidth);
  if (column > 0 && column < job.pngWidth)
    for (int y = 0; y < job.pngHeight; ++y)
      std::fill_n(job.pngRgb.begin() + (ptrdiff_t(y) * job.pngWidth + column) * 3, 3, 255);

  const AbStems stems = abSnapshotStems(scene_.name, ca.settings, ca.stats.spp, cb.settings,
                                        cb.stats.spp, std::time(nullptr));
  job.exrPath = writer_.reserveStem(snapshotFolder_, stems.a, {".exr"}) + ".exr";
  job.exrPathB = writer_.reserveStem(snapshotFolder_, stems.b, {".exr"}) + ".exr";
  job.pngPath = writer_.reserveStem(snapshotFolder_, stems.split, {".png"}) + ".png";
  job.metadata = snapshotMetadata(metaA, job.film, reference_.errorA().valid ? &reference_.errorA().metrics : nullptr);
  job.metadataB = snapshotMetadata(metaB, job.filmB, b_.error.valid ? &b_.error.metrics : nullptr);
  const auto abFields = [&](Metadata& m, AbSide side, const SessionStats& st,
                            const std::string& other) {
    m.emplace_back("paprsek.ab.side", side == AbSide::A ? "A" : "B");
    m.emplace_back("paprsek.ab.seconds", fmt("%.6g", abSeconds(st)));
    m.emplace_back("paprsek.ab.split", fmt("%.6g", abSplit_));
    m.emplace_back("paprsek.ab.other", other);
    m.emplace_back("paprsek.ab.png", job.pngPath);
    if (abEstimate_[int(side)].valid())
      m.emplace_back("paprsek.ab.estimated_relmse", fmt("%.9g", abEstimate_[int(side)].relMse()));
  };
  abFields(job.metadata, AbSide::A, ca.stats, job.exrPathB);
  abFields(job.metadataB, AbSide::B, cb.stats, job.exrPath);
  setStatus("saving " + job.exrPath + " ...", false);
  writer_.enqueue(std::move(job));
}

// --- Statistics ---------------------------------------------------------------------------------

// " ab=1 ab_a_seconds=... ..." for the stats line (and `ab off`): each side's rendering time
// (what the scheduler balances), wall-clock time, spp, samples, rates and errors.
std::string ViewerApp::abStatsFields() {
  if (!abActive()) return "";
  const SessionStats a = session_->stats(), b = b_.session->stats();
  const double ta = abSeconds(a), tb = abSeconds(b);
  const double wall = a.seconds + b.seconds;
  std::string out = " ab=1 ab_a_seconds=" + fmt("%.4f", ta) + " ab_b_seconds=" + fmt("%.4f", tb) +
                    " ab_time_ratio=" + fmt("%.4f", tb > 0 ? ta / tb : 0.0) +
                    " ab_a_wall_seconds=" + fmt("%.4f", a.seconds) +
                    " ab_b_wall_seconds=" + fmt("%.4f", b.seconds) +
                    " ab_a_spp=" + std::to_string(a.spp) + " ab_b_spp=" + std::to_string(b.spp) +
                    " ab_a_samples=" + std::to_string(a.samples) +
                    " ab_b_samples=" + std::to_string(b.samples) + " ab_a_samples_per_s=" +
                    fmt("%.0f", ta > 0 ? double(a.samples) / ta : 0.0) + " ab_b_samples_per_s=" +
                    fmt("%.0f", tb > 0 ? double(b.samples) / tb : 0.0) +
                    " ab_total_samples_per_s=" +
                    fmt("%.0f", wall > 0 ? double(a.samples + b.samples) / wall : 0.0) +
                    " ab_switches=" + std::to_string(slicer_ ? slicer_->switches() : 0) +
                    " ab_b_direct=" + name(b_.active.direct);
  for (int i = 0; i < 2; ++i)
    if (abEstimate_[i].valid())
      out += std::string(i ? " ab_b" : " ab_a") +
             "_estimated_relmse=" + fmt("%.6g", abEstimate_[i].relMse());
  if (reference_.errorA().valid) out += " ab_a_relmse=" + fmt("%.6g", reference_.errorA().metrics.relMse);
  if (b_.error.valid) out += " ab_b_relmse=" + fmt("%.6g", b_.error.metrics.relMse);
  return out;
}

// --- Lecture presets (presets.h) ----------------------------------------------------------------

std::string ViewerApp::preset(const std::string& name) {
  const Preset* p = findPreset(name);
  if (!p) return "unknown preset '" + name + "' (presets: " + presetNames() + ")";
  const std::string exeDir = executableDir();
  const std::string path = findScene(p->scene, exeDir);
  if (path.empty()) {
    std::string folders;
    for (const std::string& f : sceneFolders(exeDir)) (folders += folders.empty() ? "" : ", ") += f;
    return "preset " + name + ": its scene " + p->scene + " is in none of " + folders;
  }
  if (const std::string err = open(path); !err.empty()) return err;
  presets_.setLoading(p);  // applied by pollSceneLoad once the scene is installed
  return "";
}

std::string ViewerApp::applyPreset(const Preset& p) {
  if (!scene_.scene) return "no scene is loaded";
  RenderSettings a, b;
  const RenderSettings base = cli::settingsFor(*scene_.scene, options_.flags);
  if (const std::string err = presetSettings(p, base, a, b); !err.empty()) return err;
  const auto v = parseView(p.view);
  if (!v) return std::string("preset ") + p.name + ": unknown view '" + p.view + "'";
  restart_.setSettings(a);
  b_.wanted = b;
  abSplit_ = 0.5;
  ab(true);  // already on: the changed settings restart both sides
  changeView(*v);
  presets_.setShown(&p);
  presets_.requestReference(p, referenceTarget(), reference_);
  selectAbTab_ = false;
  selectPresetTab_ = true;
  setStatus(std::string("preset ") + p.name + ": " + p.title, false);
  log(std::string("preset name=") + p.name + " scene=" + scene_.name + " view=" + p.view +
      " a=\"" + differences(a, b, false) + "\" b=\"" + differences(a, b, true) + "\"");
  feedback_.redraw(2);
  return "";
}

// --- Panel and overlay --------------------------------------------------------------------------

void ViewerApp::drawAbSection() {
  bool on = abOn_;
  if (ImGui::Checkbox("A/B split at equal time (B)", &on)) ab(on);
  float split = float(abSplit_);
  ImGui::PushItemWidth(-110.f);
  if (ImGui::SliderFloat("divider", &split, 0.f, 1.f, "%.2f")) abSplit(double(split));
  ImGui::PopItemWidth();
  if (ImGui::Button("Copy A to B")) b_.wanted = restart_.settings();
  ImGui::SameLine();
  if (ImGui::Button("Swap A and B (Shift+B)")) swapAb();
  ImGui::TextWrapped(
      "A (left: the Render tab's settings) and B (right) render in turn with every thread, "
      "each for the same CPU time; a change to either, or to the camera, restarts both.");

  drawAbTable();

  ImGui::Spacing();
  ImGui::TextUnformatted("B's settings");
  ImGui::Separator();
  RenderSettings s = abSettingsFor(b_.wanted, restart_.settings());
  ImGui::PushID("B");
  const bool changed = b_.editor.draw(s);
  ImGui::PopID();
  if (changed) {
    if (s.width != restart_.settings().width || s.height != restart_.settings().height)
      setStatus(abSettableProblem("width"), true);
    else if (const std::string err = validate(s); !err.empty())
      setStatus("B: " + err, true);
    else
      b_.wanted = s;
  }
}

// Each side's settings, spp, time, rate, error and efficiency, and both error curves.
void ViewerApp::drawAbTable() {
  if (!abActive() || !ImGui::BeginTable("ab", 3, ImGuiTableFlags_SizingStretchProp)) return;
  const SessionStats a = session_->stats(), b = b_.session->stats();
  const SessionStats* st[2] = {&a, &b};
  const auto line = [&](const char* label, auto&& text) {
    ImGui::TableNextColumn();
    ImGui::TextDisabled("%s", label);
    for (int i = 0; i < 2; ++i) {
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(text(i).c_str());
    }
  };
  ImGui::TableNextColumn();
  ImGui::TableNextColumn();
  ImGui::TextColored(ImVec4(0.35f, 0.75f, 1.f, 1.f), "A");
  ImGui::TableNextColumn();
  ImGui::TextColored(ImVec4(1.f, 0.55f, 0.27f, 1.f), "B");
  line("settings", [&](int i) {
    return differences(restart_.activeSettings(), b_.active, i == 1);
  });
  line("spp", [&](int i) { return std::to_string(st[i]->spp); });
  line("render time", [&](int i) { return cli::formatSeconds(abSeconds(*st[i])); });
  line("samples/s", [&](int i) {
    const double t = abSeconds(*st[i]);
    return fmt("%.3f M", t > 0 ? double(st[i]->samples) / t * 1e-6 : 0.0);
  });
  const bool ref = reference_.errorA().valid && b_.error.valid;
  const auto relMse = [&](int i) {
    if (ref) return i ? b_.error.metrics.relMse : reference_.errorA().metrics.relMse;
    return abEstimate_[i].valid() ? abEstimate_[i].relMse() : 0.0;
  };
  line(ref ? "relMSE" : "est. relMSE", [&](int i) {
    return relMse(i) > 0 ? fmt("%.4g", relMse(i))
                         : "from " + std::to_string(RelMseEstimate::kMinSpp) + " spp";
  });
  line("efficiency", [&](int i) {
    const double t = abSeconds(*st[i]);
    return relMse(i) > 0 && t > 0 ? fmt("%.4g", 1.0 / (relMse(i) * t)) : std::string("-");
  });
  ImGui::EndTable();
  if (!ref)
    ImGui::TextDisabled(reference_.empty() ? "est.: the film's own estimate (no reference)"
                                           : "est.: the reference's view differs");
  const double tb = abSeconds(b);
  ImGui::TextDisabled("time A / B %.3f, %llu switches (slices up to %.0f ms)",
                      tb > 0 ? abSeconds(a) / tb : 0.0,
                      static_cast<unsigned long long>(slicer_->switches()),
                      slicer_->maxSlice() * 1e3);
  const PlotCurve refCurves[] = {{&reference_.errorA().curve, "A relMSE", kColourA},
                                 {&b_.error.curve, "B relMSE", kColourB}};
  const PlotCurve estCurves[] = {{&abEstimated_[0], "A est. relMSE", kColourA},
                                 {&abEstimated_[1], "B est. relMSE", kColourB}};
  drawConvergencePlot(ref ? refCurves : estCurves, ImGui::GetContentRegionAvail().x, 150.f);
}

void ViewerApp::drawAbOverlay() {
  if (!abActive() || !screen_->display().hasImage()) return;
  const Rect r = imageRect();
  if (r.w <= 0) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const float x = r.x + float(dividerColumn(abSplit_, screen_->display().width())) /
                            float(std::max(screen_->display().width(), 1)) * r.w;
  dl->AddLine(ImVec2(x, r.y), ImVec2(x, r.y + r.h), IM_COL32(255, 255, 255, 220), 1.5f);
  const auto label = [&](const std::string& text, bool right, ImU32 colour) {
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    const float lx = right ? x + 6.f : x - 6.f - size.x, ly = r.y + r.h - size.y - 8.f;
    dl->AddRectFilled(ImVec2(lx - 3.f, ly - 2.f), ImVec2(lx + size.x + 3.f, ly + size.y + 2.f),
                      IM_COL32(0, 0, 0, 170));
    dl->AddText(ImVec2(lx, ly), colour, text.c_str());
  };
  const std::string a = "A  " + differences(restart_.activeSettings(), b_.active, false) + "  " +
                        std::to_string(a_.stats().spp) + " spp";
  const std::string b = "B  " + differences(restart_.activeSettings(), b_.active, true) + "  " +
                        std::to_string(b_.image.stats().spp) + " spp";
  label(a, false, kColourA);
  label(b, true, kColourB);
}

}  // namespace paprsek::viewer
