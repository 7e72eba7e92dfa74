// The fuzzed entry points, shared by the libFuzzer programs (tests/fuzz/*_fuzz.cpp, clang
// only) and by fuzz_regression_test, which replays every saved crash input and every seed in
// every build. Each takes arbitrary bytes and must return normally: bad input may only raise
// SceneError or IoError (caught here); anything else (a crash, a sanitizer report, another
// exception, a hang) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>

namespace paprsek::fuzz {

/// The bytes as a scene file: parse (with the images it references), build, trace a few
/// camera paths.
void sceneJson(const uint8_t* data, size_t size);
/// The bytes as an OBJ file referenced by a fixed scene: parse, build, trace a few paths.
void objFile(const uint8_t* data, size_t size);
/// The bytes as an OpenEXR file: read, convert to a snapshot, parse the settings metadata.
void exrFile(const uint8_t* data, size_t size);
/// The bytes as a Radiance HDR environment map: load it as the scene loader does.
void hdrFile(const uint8_t* data, size_t size);

}  // namespace paprsek::fuzz
