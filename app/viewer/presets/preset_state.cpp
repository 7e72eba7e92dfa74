#include "viewer/presets/preset_state.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "imgui.h"
#include "io/exr.h"
#include "io/io_error.h"
#include "scene/scene_fingerprint.h"
#include "snapshot/snapshot.h"
#include "viewer/display/window.h"
#include "viewer/presets/reference_cache.h"
#include "viewer/restart_logic.h"

namespace paprsek::viewer {
namespace fs = std::filesystem;
namespace {

bool readBytes(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return bool(in) || in.eof();
}

}  // namespace

void PresetState::cacheStatus(const std::string& text, bool error) {
  cacheStatus_ = text;
  cacheError_ = error;
}

void PresetState::cacheFailed(const std::string& why) {
  cacheStatus(why, true);
  feedback_.status(why, true);
  feedback_.log("reference-cache error what=\"" + why + "\"");
}

void PresetState::requestReference(const Preset& p, const ReferenceTarget& t,
                                   ReferenceState& reference, bool useCache) {
  if (!reference.empty() && reference.cacheFile().empty()) {
    feedback_.log("reference-cache skipped why=\"a reference is loaded\"");
    cancelReference("a reference is loaded");
    return;
  }
  std::string problem;
  const int spp = presetReferenceSpp(std::getenv("PAPRSEK_PRESET_REF_SPP"), &problem);
  if (!problem.empty()) feedback_.status(problem, true);
  if (spp == 0) {
    cancelReference("off");
    cacheStatus("preset references are off (PAPRSEK_PRESET_REF_SPP=0)", false);
    return;
  }
  auto fail = [&](const std::string& why) {
    cancelReference("error");
    cacheFailed(why);
  };
  const std::string folder = referenceCacheFolder();
  if (const std::string err = prepareCacheFolder(folder); !err.empty()) return fail(err);
  std::string bytes;
  if (t.scenePath.empty() || !readBytes(t.scenePath, bytes))
    return fail("reference cache: cannot read the scene file '" + t.scenePath + "'");
  const Scene& scene = *t.scene.scene;
  const CameraDesc res = atResolution(t.camera, t.settings);
  const RenderSettings s =
      presetReferenceSettings(p, cli::settingsFor(scene, {}), res.width, res.height, spp);
  const uint64_t hash = referenceHash(bytes, sceneFingerprint(scene), t.camera, s);
  const std::string file =
      (fs::path(folder) / referenceFileName(t.scene.name, res.width, res.height, hash)).string();

  if (!reference.empty() && reference.cacheFile() == file) return;  // already loaded
  if (render_.session && render_.path == file) return;              // already rendering it
  if (read_.image.valid() && read_.path == file) return;            // already reading it
  cancelReference("another reference");
  if (!reference.empty()) reference.clear();  // another preset's reference: not this one's
  std::error_code ec;
  if (useCache && fs::is_regular_file(file, ec)) {
    // Read off the UI thread: the preset's first image does not wait for the file (about 0.1-0.2
    // s for 768 x 512), and poll() installs it when done.
    const RenderView view = reference.viewOf(res);
    read_.path = file;
    read_.preset = &p;
    read_.started = nowSeconds();
    read_.image = std::async(std::launch::async, [file, view] {
      ReferenceImage r = loadReference(file, view);
      Window::wake();
      return r;
    });
    cacheStatus("reading the reference from the cache: " + file, false);
    feedback_.log("reference-cache read path=" + file);
    return;
  }
  render_.session = std::make_unique<RenderSession>(t.scene.scene, s, t.camera);
  render_.path = file;
  render_.session->setProgressCallback([](const SessionStats&) { Window::wake(); });
  // Below the A/B workers: the comparison on screen keeps its cores.
  render_.session->setWorkerNice(std::min(19, workerNice_ + 9));
  render_.session->start();
  cacheStatus("rendering the reference into " + file, false);
  feedback_.log("reference-cache render path=" + file + " spp=" + std::to_string(spp) +
                " resolution=" + std::to_string(res.width) + "x" + std::to_string(res.height) +
                " max_depth=" + std::to_string(s.maxDepth));
}

void PresetState::cancelReference(const char* why) {
  if (read_.image.valid()) {
    feedback_.log("reference-cache read-cancelled path=" + read_.path + " why=\"" + why + "\"");
    read_ = {};  // waits for the read (a fraction of a second) and drops it
  }
  if (!render_.session) return;
  render_.session->stop();
  const SessionStats st = render_.session->stats();
  render_.session.reset();
  feedback_.log("reference-cache cancelled path=" + render_.path +
                " spp=" + std::to_string(st.spp) + " why=\"" + why + "\"");
  cacheStatus(std::string("reference render cancelled (") + why + ")", false);
  render_ = {};
}

void PresetState::poll(const ReferenceTarget& t, ReferenceState& reference,
                       const Install& install) {
  if (render_.session) pollRender(t, reference, install);
  pollRead(t, reference, install);
}

void PresetState::pollRender(const ReferenceTarget& t, ReferenceState& reference,
                             const Install& install) {
  const SessionStats st = render_.session->stats();
  if (st.spp != render_.shownSpp) {  // the progress bar moved
    render_.shownSpp = st.spp;
    feedback_.redraw(1);
  }
  if (!st.finished) return;
  RenderSession& session = *render_.session;
  const std::string path = render_.path;
  // A temporary file beside the cache file, renamed over it once complete: a crash or a full
  // disk never leaves a partial file under the reference's name.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::string problem;
  try {
    Metadata meta = renderMetadata(session.scene(), session.settings(), session.camera(), st);
    meta.emplace_back("paprsek.preset_reference", "1");
    writeExr(tmp, snapshotToExr(session.snapshot(), meta));
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) problem = "reference cache: cannot rename " + tmp + " to " + path + ": " + ec.message();
  } catch (const std::exception& e) {
    problem = std::string("reference cache: ") + e.what();
  }
  session.stop();
  render_ = {};
  if (!problem.empty()) {
    std::error_code ec;
    fs::remove(tmp, ec);
    return cacheFailed(problem);
  }
  feedback_.log("reference-cache rendered path=" + path + " spp=" + std::to_string(st.spp) +
                " seconds=" + fmt("%.3f", st.seconds));
  ReferenceImage r;
  if (reference.read(path, reference.viewOf(atResolution(t.camera, t.settings)), r).empty() &&
      install(std::move(r), path).empty())
    cacheStatus("reference rendered into the cache: " + path, false);
}

void PresetState::pollRead(const ReferenceTarget& t, ReferenceState& reference,
                           const Install& install) {
  if (!read_.image.valid() ||
      read_.image.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  Read read = std::move(read_);
  read_ = {};
  std::string problem;
  try {
    problem = install(read.image.get(), read.path);
  } catch (const IoError& e) {
    problem = e.what();
  }
  if (problem.empty()) {
    cacheStatus("reference from the cache: " + read.path, false);
    feedback_.log("reference-cache hit path=" + read.path +
                  " read_ms=" + fmt("%.1f", 1e3 * (nowSeconds() - read.started)));
    feedback_.redraw(1);
    return;
  }
  feedback_.log("reference-cache unreadable path=" + read.path + " what=\"" + problem +
                "\" (rendering it again)");
  if (read.preset) requestReference(*read.preset, t, reference, false);
}

void PresetState::drawReferenceStatus() const {
  if (render_.session) {
    const SessionStats st = render_.session->stats();
    const float frac = st.targetSpp > 0 ? float(st.spp) / float(st.targetSpp) : 0.f;
    char label[96];
    std::snprintf(label, sizeof label, "reference %d / %d spp, %.1f s", st.spp, st.targetSpp,
                  st.seconds);
    ImGui::ProgressBar(std::clamp(frac, 0.f, 1.f), ImVec2(-1.f, 0.f), label);
    ImGui::TextDisabled("rendered once, then cached (below A/B's priority)");
    return;
  }
  if (cacheStatus_.empty()) return;
  if (cacheError_)
    ImGui::TextColored(ImVec4(1.f, 0.45f, 0.35f, 1.f), "%s", cacheStatus_.c_str());
  else
    ImGui::TextDisabled("%s", cacheStatus_.c_str());
}

}  // namespace paprsek::viewer
