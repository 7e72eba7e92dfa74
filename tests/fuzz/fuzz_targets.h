// The fuzzed entry points, shared by the libFuzzer programs (tests/fuzz/*_fuzz.cpp, clang
// only) and by fuzz_regression_test, which replays every saved crash input and every seed in
// every build. Each takes arbitrary bytes and must return normally: bad input may only raise
// SceneError or IoError (caught here); anything else (a crash, a sanitizer report, another
// exception, a hang) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>

namespace paprsek::fuzz {

/// What an entry point did with its input (the libFuzzer programs ignore it; the regression
/// test asserts it).
enum class Outcome {
  Accepted,  ///< read (and for scenes built and traced) without error
  Rejected,  ///< refused with the loader's own error (SceneError or IoError)
};

/// The bytes as a scene file: parse (with the images it references), build, trace a few
/// camera paths. Aborts (a crash to libFuzzer) if a traced path's radiance is not finite in a
/// scene whose values cannot overflow a float (see `mayOverflow` in fuzz_targets.cpp).
Outcome sceneJson(const uint8_t* data, size_t size);
/// The bytes as an OBJ file referenced by a fixed scene: parse, build, trace a few paths
/// (finite, as above: the fixed scene's values are small).
Outcome objFile(const uint8_t* data, size_t size);
/// The bytes as an OpenEXR file: read, convert to a snapshot, parse the settings metadata.
Outcome exrFile(const uint8_t* data, size_t size);
/// The bytes as a Radiance HDR environment map: load it as the scene loader does.
Outcome hdrFile(const uint8_t* data, size_t size);
/// The bytes as a .gltf or .glb held in memory (no base folder: external files are refused):
/// parse into a SceneDesc. Only SceneError may come out of it.
Outcome gltfFile(const uint8_t* data, size_t size);

}  // namespace paprsek::fuzz
