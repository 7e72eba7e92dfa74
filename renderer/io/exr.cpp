#include "io/exr.h"

#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <thread>

#include "io/atomic_file.h"
#include "io/exr_header_check.h"
#include "io/io_error.h"

namespace paprsek {
namespace {

/// OpenEXR's output into an AtomicFile. The first error is kept: OpenEXR writes its offset
/// table from a destructor that swallows exceptions, so the caller checks failed() after it.
class AtomicOStream : public Imf::OStream {
 public:
  explicit AtomicOStream(AtomicFile& file) : Imf::OStream(file.path().c_str()), f_(file) {}
  void write(const char c[], int n) override {
    guard([&] { f_.write(c, size_t(n)); });
  }
  uint64_t tellp() override { return f_.position(); }
  void seekp(uint64_t pos) override {
    guard([&] { f_.seek(pos); });
  }
  const std::optional<IoError>& failed() const { return error_; }

 private:
  template <typename F>
  void guard(F&& f) {
    if (error_) throw *error_;
    try {
      f();
    } catch (const IoError& e) {
      error_ = e;
      throw;
    }
  }
  AtomicFile& f_;
  std::optional<IoError> error_;
};

/// OpenEXR's thread pool on every core, started once; returns the threads to write with. A
/// forked child (the tests' rlimit checks) has none of its parent's pool threads: it writes
/// on its own thread rather than wait for them forever.
int exrThreads() {
  static const pid_t owner = [] {
    const unsigned n = std::thread::hardware_concurrency();
    Imf::setGlobalThreadCount(int(n > 1 ? n : 0));
    return ::getpid();
  }();
  return ::getpid() == owner ? Imf::globalThreadCount() : 0;
}

Imf::Compression toImf(ExrCompression c) {
  switch (c) {
    case ExrCompression::Zip: return Imf::ZIP_COMPRESSION;
    case ExrCompression::Zips: return Imf::ZIPS_COMPRESSION;
    case ExrCompression::Piz: return Imf::PIZ_COMPRESSION;
    case ExrCompression::Rle: return Imf::RLE_COMPRESSION;
    case ExrCompression::None: return Imf::NO_COMPRESSION;
  }
  return Imf::ZIP_COMPRESSION;
}

/// Reads from bytes in memory: the file is read once, checked, then handed to OpenEXR.
class MemoryIStream : public Imf::IStream {
 public:
  explicit MemoryIStream(const std::string& bytes) : Imf::IStream("<memory>"), b_(bytes) {}
  bool read(char c[], int n) override {
    if (n < 0 || size_t(n) > b_.size() - pos_)
      throw std::runtime_error("early end of file (truncated?)");
    std::memcpy(c, b_.data() + pos_, size_t(n));
    pos_ += size_t(n);
    return pos_ < b_.size();
  }
  uint64_t tellg() override { return pos_; }
  void seekg(uint64_t pos) override { pos_ = size_t(std::min<uint64_t>(pos, b_.size())); }
  void clear() override {}

 private:
  const std::string& b_;
  size_t pos_ = 0;
};

// Images may not claim more pixels than this, nor decode to more float data than the file
// could plausibly hold: deflate's ratio is at most about 1032:1 and a float is at most twice
// the size of the stored half; DWA stores one DC value per 8 x 8 block before deflate, so it
// gets 64 times more.
constexpr long long kMaxSide = 65536, kMaxPixels = 1ll << 28;
constexpr double kMaxExpansion = 4096.0, kMaxExpansionDwa = 64 * 4096.0;
constexpr size_t kAlwaysAllowedBytes = size_t(4) << 20;

void setOpenExrLimits() {
  static const bool once = [] {
    Imf::Header::setMaxImageSize(int(kMaxSide), int(kMaxSide));
    Imf::Header::setMaxTileSize(8192, 8192);
    return true;
  }();
  (void)once;
}

const char* const kRgb[3] = {"R", "G", "B"};

std::string channelName(const ExrLayer& l, int c) {
  const std::string base = l.channels == 3 ? kRgb[c] : "Y";
  return l.name.empty() ? base : l.name + "." + base;
}

}  // namespace

const ExrLayer* ExrImage::layer(const std::string& name) const {
  for (const ExrLayer& l : layers)
    if (l.name == name) return &l;
  return nullptr;
}

const std::string* ExrImage::attribute(const std::string& name) const {
  for (const auto& [k, v] : attributes)
    if (k == name) return &v;
  return nullptr;
}

const char* name(ExrCompression c) {
  switch (c) {
    case ExrCompression::Zip: return "zip";
    case ExrCompression::Zips: return "zips";
    case ExrCompression::Piz: return "piz";
    case ExrCompression::Rle: return "rle";
    case ExrCompression::None: return "none";
  }
  return "zip";
}

bool parseExrCompression(const std::string& text, ExrCompression& out) {
  for (ExrCompression c : {ExrCompression::Zip, ExrCompression::Zips, ExrCompression::Piz,
                           ExrCompression::Rle, ExrCompression::None})
    if (text == name(c)) {
      out = c;
      return true;
    }
  return false;
}

void writeExrBands(const std::string& path, int width, int height,
                   const std::vector<ExrLayerSpec>& layers,
                   const std::vector<std::pair<std::string, std::string>>& attributes,
                   const ExrBandFill& fill, int bandRows, ExrCompression compression) {
  if (width <= 0 || height <= 0) throw IoError(path, "image has no pixels");
  const int threads = exrThreads();
  bandRows = std::clamp(bandRows, 1, height);
  try {
    Imf::Header header(width, height);
    header.compression() = toImf(compression);
    for (const auto& [k, v] : attributes) header.insert(k, Imf::StringAttribute(v));
    std::vector<ExrLayer> band(layers.size());
    for (size_t k = 0; k < layers.size(); ++k) {
      band[k].name = layers[k].name;
      band[k].channels = layers[k].channels;
      band[k].data.resize(size_t(width) * size_t(bandRows) * size_t(layers[k].channels));
      for (int c = 0; c < band[k].channels; ++c)
        header.channels().insert(channelName(band[k], c), Imf::Channel(Imf::FLOAT));
    }
    AtomicFile out(path);
    AtomicOStream os(out);
    {
      Imf::OutputFile file(os, header, threads);
      for (int y0 = 0; y0 < height; y0 += bandRows) {
        const int y1 = std::min(height, y0 + bandRows);
        fill(y0, y1, band);
        // The slices address the band as if it held the whole image from row 0.
        Imf::FrameBuffer fb;
        for (const ExrLayer& l : band) {
          const size_t xStride = sizeof(float) * size_t(l.channels);
          const size_t yStride = xStride * size_t(width);
          if (l.data.size() < size_t(y1 - y0) * size_t(width) * size_t(l.channels))
            throw IoError(path, "layer '" + l.name + "' has the wrong size");
          for (int c = 0; c < l.channels; ++c) {
            char* base = (char*)(l.data.data() + c) - ptrdiff_t(y0) * ptrdiff_t(yStride);
            fb.insert(channelName(l, c), Imf::Slice(Imf::FLOAT, base, xStride, yStride));
          }
        }
        file.setFrameBuffer(fb);
        file.writePixels(y1 - y0);
      }
    }
    if (os.failed()) throw *os.failed();
    out.commit();
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot write OpenEXR: ") + e.what());
  }
}

void writeExr(const std::string& path, const ExrImage& img, ExrCompression compression) {
  if (img.width <= 0 || img.height <= 0) throw IoError(path, "image has no pixels");
  const size_t n = size_t(img.width) * img.height;
  std::vector<ExrLayerSpec> specs;
  for (const ExrLayer& l : img.layers) {
    if (l.data.size() != n * size_t(l.channels))
      throw IoError(path, "layer '" + l.name + "' has the wrong size");
    specs.push_back({l.name, l.channels});
  }
  const int bandRows = std::max(16, (1 << 20) / img.width);
  writeExrBands(
      path, img.width, img.height, specs, img.attributes,
      [&](int y0, int y1, std::vector<ExrLayer>& band) {
        for (size_t k = 0; k < band.size(); ++k) {
          const size_t row = size_t(img.width) * size_t(band[k].channels);
          std::copy(img.layers[k].data.begin() + ptrdiff_t(row * y0),
                    img.layers[k].data.begin() + ptrdiff_t(row * y1), band[k].data.begin());
        }
      },
      bandRows, compression);
}

ExrImage readExr(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path, "is a folder, not an image");
  return decodeExr(readFile(path), path);  // readFile throws IoError
}

ExrImage decodeExr(const std::string& bytes, const std::string& path) {
  ExrImage img;
  checkExrHeaders(bytes, path);
  setOpenExrLimits();
  try {
    MemoryIStream stream(bytes);
    Imf::InputFile file(stream);
    const Imf::Header& h = file.header();
    const Imath::Box2i dw = h.dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1;
    const long long hgt = (long long)dw.max.y - dw.min.y + 1;
    if (w <= 0 || hgt <= 0 || w > kMaxSide || hgt > kMaxSide || w * hgt > kMaxPixels)
      throw IoError(path,
                    "unsupported data window " + std::to_string(w) + " x " + std::to_string(hgt));
    img.width = int(w);
    img.height = int(hgt);
    for (auto it = h.begin(); it != h.end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        img.attributes.emplace_back(it.name(), s->value());

    // Group channels into layers: prefix before the last '.'.
    std::map<std::string, std::vector<std::string>> groups;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
      const std::string name = it.name();
      const size_t dot = name.rfind('.');
      groups[dot == std::string::npos ? "" : name.substr(0, dot)].push_back(name);
    }
    const size_t n = size_t(img.width) * img.height;
    size_t floats = 0;
    for (const auto& group : groups) {
      bool rgb = false;
      for (const auto& c : group.second) {
        const std::string base = c.substr(c.rfind('.') == std::string::npos ? 0 : c.rfind('.') + 1);
        rgb = rgb || base == "R" || base == "G" || base == "B";
      }
      floats += n * (rgb ? 3 : 1);
    }
    const bool dwa =
        h.compression() == Imf::DWAA_COMPRESSION || h.compression() == Imf::DWAB_COMPRESSION;
    if (double(floats) * sizeof(float) >
        std::max(double(kAlwaysAllowedBytes),
                 (dwa ? kMaxExpansionDwa : kMaxExpansion) * double(bytes.size())))
      throw IoError(path, "claims " + std::to_string(w) + " x " + std::to_string(hgt) +
                              " pixels in " + std::to_string(groups.size()) +
                              " layers, far more than a file of " + std::to_string(bytes.size()) +
                              " bytes can hold (truncated or corrupt?)");
    Imf::FrameBuffer fb;
    for (const auto& group : groups) {
      // (No structured binding: clang 14 cannot capture one in the lambda below.)
      const std::string& layerName = group.first;
      const std::vector<std::string>& chans = group.second;
      const auto has = [&](const char* suffix) {
        const std::string full = layerName.empty() ? suffix : layerName + "." + suffix;
        for (const auto& c : chans)
          if (c == full) return true;
        return false;
      };
      ExrLayer l;
      l.name = layerName;
      std::vector<std::string> use;
      if (has("R") || has("G") || has("B")) {
        l.channels = 3;
        for (const char* c : kRgb) use.push_back(layerName.empty() ? c : layerName + "." + c);
      } else {
        l.channels = 1;
        use.push_back(has("Y") ? (layerName.empty() ? "Y" : layerName + ".Y") : chans.front());
      }
      l.data.assign(n * l.channels, 0.f);
      img.layers.push_back(std::move(l));
      ExrLayer& stored = img.layers.back();
      for (int c = 0; c < stored.channels; ++c) {
        // Missing channels (e.g. only R and G) read as 0 through the fill value.
        const ptrdiff_t origin = (ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * img.width) *
                                 ptrdiff_t(sizeof(float)) * stored.channels;
        char* base = reinterpret_cast<char*>(stored.data.data() + c) - origin;
        fb.insert(use[c], Imf::Slice(Imf::FLOAT, base, sizeof(float) * stored.channels,
                                     sizeof(float) * stored.channels * img.width, 1, 1, 0.0));
      }
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot read OpenEXR: ") + e.what());
  }
  return img;
}

}  // namespace paprsek
