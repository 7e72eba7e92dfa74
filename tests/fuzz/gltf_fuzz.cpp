// libFuzzer target: arbitrary bytes through paprsek::fuzz::gltfFile (see fuzz_targets.h).
#include "fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  paprsek::fuzz::gltfFile(data, size);
  return 0;
}
