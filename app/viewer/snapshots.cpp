#include "viewer/snapshots.h"

#include <cstdio>

#include "viewer/display/window.h"

namespace paprsek::viewer {

Snapshots::Snapshots(std::string folder, Feedback& feedback)
    : feedback_(feedback), folder_(std::move(folder)) {
  writer_.setNotify([] { Window::wake(); });
}

std::string Snapshots::reserve(const std::string& stem, const std::vector<std::string>& exts) {
  return writer_.reserveStem(folder_, stem, exts);
}

void Snapshots::save(SnapshotJob job) {
  feedback_.status("saving " + job.exrPath + " ...", false);
  writer_.enqueue(std::move(job));
}

void Snapshots::poll() {
  for (const SnapshotResult& r : writer_.takeResults()) {
    if (r.ok) {
      lastExr_ = r.exrPath;
      lastPng_ = r.pngPath;
      feedback_.status("saved " + r.exrPath + (r.exrPathB.empty() ? "" : ", " + r.exrPathB) +
                           " and " + r.pngPath,
                       false);
      feedback_.log("snapshot exr=" + r.exrPath + " png=" + r.pngPath +
                    (r.exrPathB.empty() ? std::string() : " exr_b=" + r.exrPathB));
    } else {
      feedback_.status("snapshot failed: " + r.error, true);
      feedback_.log("snapshot-error what=\"" + r.error + "\"");
    }
  }
}

void Snapshots::finish() {
  writer_.waitIdle();
  for (const SnapshotResult& r : writer_.takeResults())
    if (!r.ok) std::fprintf(stderr, "paprsek: snapshot failed: %s\n", r.error.c_str());
}

Metadata Snapshots::metadata(const Scene& scene, const SessionCapture& cap,
                             const FilmSnapshot& film, View view, const DisplayParams& params,
                             const ReferenceImage* reference, const ErrorMetrics* metrics) {
  Metadata meta = renderMetadata(scene, cap.settings, cap.camera, cap.stats);
  meta.emplace_back("paprsek.viewer.view", kViewNames[int(view)]);
  if (const std::string partial = partialLayerNames(film.partialLayers); !partial.empty())
    meta.emplace_back("paprsek.partial_layers", partial);
  meta.emplace_back("paprsek.viewer.exposure", fmt("%.9g", params.exposure));
  meta.emplace_back("paprsek.viewer.filmic", params.filmic ? "1" : "0");
  if (reference) {
    meta.emplace_back("paprsek.reference", reference->path);
    if (metrics) {
      meta.emplace_back("paprsek.error.mse", fmt("%.9g", metrics->mse));
      meta.emplace_back("paprsek.error.relmse", fmt("%.9g", metrics->relMse));
      meta.emplace_back("paprsek.error.relae", fmt("%.9g", metrics->relAe));
    }
  }
  return meta;
}

}  // namespace paprsek::viewer
