// The presets' references (viewer/reference_cache.h): loaded from the cache when there, else
// rendered by a third session below the A/B workers, written atomically into the cache (the
// writer and metadata of `paprsek reference`) and loaded, with a progress bar in the Presets
// tab. Leaving the preset or opening another scene cancels the render.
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
#include "viewer/viewer_app.h"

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

void ViewerApp::presetReference(const Preset& p, bool useCache) {
  if (!reference_.empty() && autoReference_.empty()) {
    log("reference-cache skipped why=\"a reference is loaded\"");
    cancelPresetReference("a reference is loaded");
    return;
  }
  std::string problem;
  const int spp = presetReferenceSpp(std::getenv("PAPRSEK_PRESET_REF_SPP"), &problem);
  if (!problem.empty()) setStatus(problem, true);
  if (spp == 0) {
    cancelPresetReference("off");
    refCacheStatus_ = "preset references are off (PAPRSEK_PRESET_REF_SPP=0)";
    refCacheError_ = false;
    return;
  }
  auto fail = [this](const std::string& why) {
    cancelPresetReference("error");
    refCacheStatus_ = why;
    refCacheError_ = true;
    setStatus(why, true);
    log("reference-cache error what=\"" + why + "\"");
  };
  const std::string folder = referenceCacheFolder();
  if (const std::string err = prepareCacheFolder(folder); !err.empty()) return fail(err);
  std::string bytes;
  if (scenePath_.empty() || !readBytes(scenePath_, bytes))
    return fail("reference cache: cannot read the scene file '" + scenePath_ + "'");
  const CameraDesc camera = restart_.camera();
  CameraDesc res = camera;  // at the render's resolution
  if (restart_.settings().width > 0) res.width = restart_.settings().width;
  if (restart_.settings().height > 0) res.height = restart_.settings().height;
  const RenderSettings s =
      presetReferenceSettings(p, cli::settingsFor(*scene_.scene, {}), res.width, res.height, spp);
  const uint64_t hash = referenceHash(bytes, sceneFingerprint(*scene_.scene), camera, s);
  const std::string file =
      (fs::path(folder) / referenceFileName(scene_.name, res.width, res.height, hash)).string();

  if (!reference_.empty() && autoReference_ == file) return;  // this preset's, already loaded
  if (refJob_.session && refJob_.path == file) return;        // already rendering it
  if (refRead_.image.valid() && refRead_.path == file) return;  // already reading it
  cancelPresetReference("another reference");
  if (!reference_.empty()) {  // another preset's reference: not this one's
    reference_ = {};
    autoReference_.clear();
    log("reference cleared=1");
  }
  std::error_code ec;
  if (useCache && fs::is_regular_file(file, ec)) {
    // Read off the UI thread: the preset's first image does not wait for the file (about 0.1-0.2
    // s for 768 x 512), and pollReferenceRead installs it when done.
    const RenderView view = currentView();
    refRead_.path = file;
    refRead_.preset = &p;
    refRead_.started = nowSeconds();
    refRead_.image = std::async(std::launch::async, [file, view] {
      ReferenceImage r = viewer::loadReference(file, view);
      Window::wake();
      return r;
    });
    refCacheStatus_ = "reading the reference from the cache: " + file;
    refCacheError_ = false;
    log("reference-cache read path=" + file);
    return;
  }
  refJob_.session = std::make_unique<RenderSession>(scene_.scene, s, camera);
  refJob_.path = file;
  refJob_.scene = scene_.name;
  refJob_.session->setProgressCallback([](const SessionStats&) { Window::wake(); });
  // Below the A/B workers: the comparison on screen keeps its cores.
  refJob_.session->setWorkerNice(std::min(19, options_.workerNice + 9));
  refJob_.session->start();
  refCacheStatus_ = "rendering the reference into " + file;
  refCacheError_ = false;
  log("reference-cache render path=" + file + " spp=" + std::to_string(spp) +
      " resolution=" + std::to_string(res.width) + "x" + std::to_string(res.height) +
      " max_depth=" + std::to_string(s.maxDepth));
}

void ViewerApp::pollReferenceRead() {
  if (!refRead_.image.valid() ||
      refRead_.image.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  ReferenceRead read = std::move(refRead_);
  refRead_ = {};
  std::string problem;
  try {
    problem = installReference(read.image.get(), read.path, true);
  } catch (const IoError& e) {
    problem = e.what();
  }
  if (problem.empty()) {
    refCacheStatus_ = "reference from the cache: " + read.path;
    refCacheError_ = false;
    log("reference-cache hit path=" + read.path +
        " read_ms=" + fmt("%.1f", 1e3 * (nowSeconds() - read.started)));
    feedback_.redraw(1);
    return;
  }
  log("reference-cache unreadable path=" + read.path + " what=\"" + problem +
      "\" (rendering it again)");
  if (read.preset) presetReference(*read.preset, false);
}

void ViewerApp::cancelPresetReference(const char* why) {
  if (refRead_.image.valid()) {
    log("reference-cache read-cancelled path=" + refRead_.path + " why=\"" + why + "\"");
    refRead_ = {};  // waits for the read (a fraction of a second) and drops it
  }
  if (!refJob_.session) return;
  refJob_.session->stop();
  const SessionStats st = refJob_.session->stats();
  refJob_.session.reset();
  log("reference-cache cancelled path=" + refJob_.path + " spp=" + std::to_string(st.spp) +
      " why=\"" + why + "\"");
  refCacheStatus_ = std::string("reference render cancelled (") + why + ")";
  refCacheError_ = false;
  refJob_ = {};
}

void ViewerApp::pollPresetReference() {
  if (!refJob_.session) return;
  const SessionStats st = refJob_.session->stats();
  if (st.spp != refJob_.shownSpp) {  // the progress bar moved
    refJob_.shownSpp = st.spp;
    feedback_.redraw(1);
  }
  if (!st.finished) return;
  RenderSession& session = *refJob_.session;
  const std::string path = refJob_.path;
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
  refJob_ = {};
  if (!problem.empty()) {
    std::error_code ec;
    fs::remove(tmp, ec);
    refCacheStatus_ = problem;
    refCacheError_ = true;
    setStatus(problem, true);
    log("reference-cache error what=\"" + problem + "\"");
    return;
  }
  log("reference-cache rendered path=" + path + " spp=" + std::to_string(st.spp) +
      " seconds=" + fmt("%.3f", st.seconds));
  if (loadReferenceFile(path, true).empty()) {
    refCacheStatus_ = "reference rendered into the cache: " + path;
    refCacheError_ = false;
  }
}

void ViewerApp::drawPresetReference() {
  if (refJob_.session) {
    const SessionStats st = refJob_.session->stats();
    const float frac = st.targetSpp > 0 ? float(st.spp) / float(st.targetSpp) : 0.f;
    char label[96];
    std::snprintf(label, sizeof label, "reference %d / %d spp, %.1f s", st.spp, st.targetSpp,
                  st.seconds);
    ImGui::ProgressBar(std::clamp(frac, 0.f, 1.f), ImVec2(-1.f, 0.f), label);
    ImGui::TextDisabled("rendered once, then cached (below A/B's priority)");
    return;
  }
  if (refCacheStatus_.empty()) return;
  if (refCacheError_)
    ImGui::TextColored(ImVec4(1.f, 0.45f, 0.35f, 1.f), "%s", refCacheStatus_.c_str());
  else
    ImGui::TextDisabled("%s", refCacheStatus_.c_str());
}

}  // namespace paprsek::viewer
