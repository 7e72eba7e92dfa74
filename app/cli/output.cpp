#include "cli/output.h"

#include <unistd.h>

#include <filesystem>

#include "cli/args.h"

namespace paprsek::cli {

void checkWritableFolder(const std::string& file, const std::string& flag) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::path(file).parent_path().empty() ? fs::path(".") : fs::path(file).parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw UsageError(flag + " " + file + ": folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError(flag + " " + file + ": folder '" + dir.string() + "' is not writable");
  if (fs::is_directory(file, ec)) throw UsageError(flag + " " + file + ": is a folder");
}

// What the reference-noise figure rests on (metrics/reference_noise.h).
std::string referenceNoiseBasis(const ExrImage& ref) {
  const std::string* k = ref.attribute("paprsek.replicates");
  if (k && ref.layer("mean_variance"))
    return "from the spread of " + *k + " independently scrambled replicates";
  const std::string* sampler = ref.attribute("paprsek.setting.sampler");
  const std::string name = sampler ? *sampler : "independent";
  if (name == "sobol" || name == "zsobol")
    return "an independent-samples estimate, but the reference used " + name +
           ", whose real noise is usually far lower: this overstates it (merge independently "
           "seeded replicates for a direct estimate)";
  if (name == "correlated")
    return "per pixel; the reference's pixels share one sequence, so its errors are "
           "correlated across the image";
  return "from its per-pixel sample variance (independent samples)";
}

}  // namespace paprsek::cli
