// paprsek: an interactive, progressive CPU path tracer. Entry point: dispatches subcommands.
#include <cstdio>
#include <cstring>
#include <string>

#include "cli/args.h"
#include "cli/commands.h"
#include "io/io_error.h"
#include "scene/scene_error.h"
#include "snapshot/snapshot.h"

namespace {

const char* kUsage = R"(paprsek — an interactive, progressive CPU path tracer

usage:
  paprsek                            the viewer on the embedded Cornell box (no display:
                                     a headless render of it instead)
  paprsek view [SCENE] [options]     the interactive viewer (paprsek SCENE too); a SCENE
                                     is a .json scene or a glTF 2.0 file (.gltf, .glb)
  paprsek render [SCENE] [options]   headless render to EXR + PNG (default scene: the
                                     embedded Cornell box)
  paprsek reference [SCENE] --spp N -o REF.exr [options]
                                     a long render with checkpoints; split into jobs
  paprsek merge A.exr B.exr ... -o OUT.exr
                                     combine independent renders exactly
  paprsek compare IMG.exr REF.exr [--error-png E.png] [--regions R.json]
                                     MSE, relMSE, relative absolute error, NaN count
  paprsek converge [SCENE] --ref REF.exr --time S --config 'k=v ...' [--config ...]
                                     error against time per configuration: CSV, plot and
                                     efficiency table
  paprsek converge --combine PREFIX.part-*.json -o PREFIX
                                     the same outputs from the parts of converge --only
  paprsek --help | --version

scene options (view, render, reference, converge):
  --gltf-scene N          a glTF file's scene N (default: the file's default scene)
  --camera NAME|INDEX     a glTF file's camera: a node or camera name, or the index among
                          the scene's camera nodes (default: the first; none: framed)
  --env FILE.exr          an environment map (.exr, .hdr) replacing the scene's; a glTF file
                          without any light is lit by the embedded studio map otherwise

view options (keys: press H in the viewer):
  --ref REF.exr           a reference: live error metrics, difference views, error plot
  --snapshots DIR         where S saves EXR + PNG snapshots (default: snapshots)
  --exposure E            display exposure in stops (default 0)
  --window WxH            window size (default: fit the image beside the panel)
  --preview-block K       preview 1 sample per KxK pixels after each change (0: off)
  --max-fps F             frame-rate cap (default 30)
  --worker-nice N         render workers N nice levels below the UI (default 10; 0: the
                          same priority, more samples/s beside other busy jobs)
  --script "CMD; CMD"     scripted input, or a file of commands (see app/viewer/script.h)
  --log                   machine-readable "[viewer] ..." lines on stdout
  --target-relmse X       pause each view once its estimated relMSE is at most X (as render;
                          the panel shows the estimate and the predicted time to reach X)
  --layers SET            optional film layers from the start (as render; a view adds
                          its own when opened)
  --preset NAME           a comparison of the lecture: its scene, A and B side by side at
                          equal time, the view, the claim and the figure measured (no SCENE;
                          --preset list describes them): fig2-bsdf-light, fig2-light-mis,
                          fig4-layers, fig5-8-bsdf-map, fig5-8-map-mis, sec1-survival,
                          sec3-roulette, sec9-light-selection, sec1-correlated, samplers-sobol,
                          tree-lobe, ears-roulette, guided-caustic

render options:
  -o, --output FILE.exr   output (default: <scene name>.exr); a PNG is written beside it
  --exposure E            PNG exposure in stops (default 0)
  --layers SET            optional layers to keep and write: parts (emitted, direct_light,
                          direct_bsdf, indirect), aovs (albedo, normal), all, or none
                          (default: the mean, variance and spp only; 56 bytes per pixel,
                          +104 for parts, +28 for aovs)
  --exr-compression C     zip, zips, piz, rle (default: lossless, fastest to write at
                          high resolutions) or none
  --quiet                 no progress bar
  --target-relmse X       stop once the relMSE estimated from the film's variance / spp is
                          at most X (not before 16 spp); --spp and --time cap it. Unbiased
                          for independent samples; overstates sobol's and zsobol's error
                          (then it stops late, never early)

reference options:
  -o FILE.exr             output, rewritten at every checkpoint
  --checkpoint C          write a checkpoint every C spp (default: spp / 16)
  --job J --jobs K        render only job J's share (0 <= J < K) of the samples; merge the
                          K outputs with paprsek merge
  --resume                continue FILE.exr from its last checkpoint
  --layers SET            as render
  --print-range           print the whole reference's samples (SEED:FIRST+COUNT), render nothing
  --target-relmse X       stop at the first checkpoint estimated at relMSE <= X (one job)

merge options:  -o OUT.exr (a PNG is written beside), --exposure E
  --expect RANGES         refuse unless the renders hold these samples (SEED:FIRST+COUNT,...),
                          naming the missing ones; a single render is then accepted

compare options:
  --error-png FILE        false-colour relative squared error (log10; green = NaN/Inf)
  --range LO:HI           its log10 range (default -6:0)
  --regions FILE.json     metrics inside named regions ({"regions": [{"name", "box":
                          [x0, y0, x1, y1]}]}, fractions of the image from its top-left)

converge options:
  --ref REF.exr           the reference (a different seed is used for the configurations)
  --time S                rendering seconds per configuration (or --spp N alone)
  --config 'k=v ...'      one configuration: settings keys as below without "--", e.g.
                          'direct=mis survival=rr-albedo'; repeat for each (default direct=mis)
  -o PREFIX               PREFIX.csv, PREFIX.md, PREFIX.gp, PREFIX.png (default <scene>-converge)
  --spp N                 stop doubling at N spp
  --only I                measure configuration I (0-based) only: PREFIX.part-I.json, for
                          converge --combine (one job per configuration)
  other settings flags apply to every configuration

settings (any command that renders; the scene file's "render" object sets defaults):
  --spp N                 target samples per pixel (default 64)
  --time S                render for S seconds (without --spp: no spp target)
  --threads N             worker threads (default: all cores)
  --seed S                random seed (default 0)
  --first-sample I        index of the first sample per pixel (default 0): renders of
                          disjoint sample ranges are independent and merge exactly
  --width W --height H    override the camera's resolution
  --estimator best|lecture                the bundle the settings below start from (default
                          best: the measured defaults shown here; lecture: independent
                          samples, roulette from the first hit, balance heuristic, power
                          pick, area sampling); the flags below refine it
  --direct mis|bsdf|light                 direct-lighting technique (default mis)
  --heuristic balance|power               MIS heuristic (default power)
  --lights all|uniform|power|heuristic|tree|auto   light selection (default auto: tree with
                          more than 8 emitters or a glossy surface, power otherwise)
  --survival max-depth|threshold|rr-albedo|rr-ratio|rr-throughput|adrrs|ears
                          how paths end (default rr-albedo); adrrs and ears learn
                          roulette and splitting from the render (docs/estimator.md)
  --guiding off|sd-tree   path guiding: directions also drawn from a distribution of the
                          incident light learned per region (default off; docs/estimator.md)
  --guide-probability X   share of the directions drawn from the guide (default 0.5, <= 0.95);
                          under --guide-mix learned, until a region has learned its own
  --guide-mix learned|fixed
                          the guide's share learned per region from the render (default
                          learned) or --guide-probability everywhere
  --max-depth N           bounces; a safety cap for the unbiased strategies (default 64)
  --rr-start N            first vertex where roulette may end a path (default 3;
                          the lecture plays it from the first hit: 1)
  --threshold X           throughput cut-off of --survival threshold (default 0.01)
  --env-sampling mis|bsdf|map             environment sampling (default mis)
  --sampler independent|sobol|zsobol|correlated   random numbers (default sobol)
  --sampler-spp N         zsobol: the spp its blue noise is laid out for (default: --spp)
  --light-sampling area|solid-angle|auto  emitting triangles by area or solid angle (default area)
  --tree-importance bsdf|cosine           what --lights tree weighs nodes by at the receiver:
                          the BSDF's lobe (GGX: near the mirror direction) or the cosine alone
                          (default bsdf)
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace paprsek;
  try {
    const std::string cmd = argc > 1 ? argv[1] : "";
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (cmd == "--version") {
      std::printf("paprsek %s\n", programVersion());
      return 0;
    }
    if (cmd == "render") {
      cli::Args args(argc, argv, 2);
      return cli::renderCommand(args);
    }
    const std::pair<const char*, int (*)(cli::Args&)> tools[] = {
        {"reference", cli::referenceCommand},
        {"merge", cli::mergeCommand},
        {"compare", cli::compareCommand},
        {"converge", cli::convergeCommand},
    };
    for (const auto& [name, run] : tools)
      if (cmd == name) {
        cli::Args args(argc, argv, 2);
        return run(args);
      }
    // `paprsek`, `paprsek --flags` and `paprsek SCENE.json|.gltf|.glb` open the viewer too.
    const bool sceneFile = cli::isScenePath(cmd);
    const bool bare = cmd.empty() || cmd[0] == '-';
    if (bare || cmd == "view" || sceneFile) {
#ifdef PAPRSEK_HAVE_VIEWER
      cli::Args args(argc, argv, bare || sceneFile ? 1 : 2);
      return cli::viewCommand(args, cmd.empty() || (bare && !sceneFile));
#else
      std::fprintf(stderr,
                   "paprsek: this build has no viewer (PAPRSEK_BUILD_VIEWER=OFF); for a "
                   "headless render use: paprsek render [SCENE] --spp N -o out.exr\n");
      if (!bare) return 1;
      cli::Args args(argc, argv, 1);
      return cli::renderCommand(args);
#endif
    }
    std::fprintf(stderr, "paprsek: unknown command '%s' (see paprsek --help)\n", cmd.c_str());
    return 2;
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "paprsek: %s\n", e.what());
    return 2;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "paprsek: scene error: %s\n", e.what());
    return 1;
  } catch (const IoError& e) {
    std::fprintf(stderr, "paprsek: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr,
                 "paprsek: out of memory (the scene or the resolution is too large for the memory "
                 "available)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paprsek: error: %s\n", e.what());
    return 1;
  }
}
