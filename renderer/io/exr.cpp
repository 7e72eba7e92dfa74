#include "io/exr.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>

#include <cstring>
#include <map>

#include "io/atomic_file.h"
#include "io/io_error.h"

namespace paprsek {
namespace {

class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("<memory>") {}
  void write(const char c[], int n) override {
    if (pos_ + size_t(n) > buf_.size()) buf_.resize(pos_ + size_t(n));
    std::memcpy(&buf_[pos_], c, size_t(n));
    pos_ += size_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = size_t(pos); }
  const std::string& bytes() const { return buf_; }

 private:
  std::string buf_;
  size_t pos_ = 0;
};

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

void writeExr(const std::string& path, const ExrImage& img) {
  if (img.width <= 0 || img.height <= 0) throw IoError(path, "image has no pixels");
  try {
    Imf::Header header(img.width, img.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    for (const auto& [k, v] : img.attributes) header.insert(k, Imf::StringAttribute(v));
    Imf::FrameBuffer fb;
    const size_t n = size_t(img.width) * img.height;
    for (const ExrLayer& l : img.layers) {
      if (l.data.size() != n * size_t(l.channels))
        throw IoError(path, "layer '" + l.name + "' has the wrong size");
      for (int c = 0; c < l.channels; ++c) {
        const std::string ch = channelName(l, c);
        header.channels().insert(ch, Imf::Channel(Imf::FLOAT));
        fb.insert(ch, Imf::Slice(Imf::FLOAT, (char*)(l.data.data() + c), sizeof(float) * l.channels,
                                 sizeof(float) * l.channels * img.width));
      }
    }
    MemoryOStream os;
    {
      Imf::OutputFile file(os, header);
      file.setFrameBuffer(fb);
      file.writePixels(img.height);
    }
    writeFileAtomic(path, os.bytes());
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    throw IoError(path, std::string("cannot write OpenEXR: ") + e.what());
  }
}

ExrImage readExr(const std::string& path) {
  ExrImage img;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& h = file.header();
    const Imath::Box2i dw = h.dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1;
    const long long hgt = (long long)dw.max.y - dw.min.y + 1;
    if (w <= 0 || hgt <= 0 || w > 65536 || hgt > 65536 || w * hgt > (1ll << 28))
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
