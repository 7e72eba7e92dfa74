// A 64-bit fingerprint of what a scene renders: geometry, materials, lights, environment (not
// the camera, which the metadata records separately, nor file paths). Two renders merge only if
// their fingerprints agree, so jobs may load the scene from different paths or machines.
// Whatever a scene gains that changes the image must be hashed here too.
#pragma once

#include <cstdint>
#include <string>

namespace paprsek {

class Scene;

uint64_t sceneFingerprint(const Scene& scene);
/// 16 lower-case hex digits.
std::string fingerprintHex(uint64_t fingerprint);

}  // namespace paprsek
