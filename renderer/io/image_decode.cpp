#include "io/image_decode.h"

// jpeglib.h needs size_t and FILE declared before it.
#include <cstdio>
#include <cstring>
// clang-format off
#include <jpeglib.h>
// clang-format on
#include <png.h>

#include <csetjmp>

#include "io/io_error.h"

namespace paprsek {
namespace {

// Deflate cannot expand its input more than about 1032:1 (a 258-byte match per 2 bits at
// best), so a PNG whose rows need more bytes than that of the whole file claims data it does
// not hold; refusing it keeps a 100-byte file from allocating gigabytes.
constexpr double kMaxDeflateRatio = 1100.0;
// A JPEG needs at least one Huffman code (>= 1 bit) per 8x8 block of each component in its
// first scan, so one byte of file holds at most 8 blocks of 64 texels of one component: 512
// output bytes for grey, 1536 for RGB. With the headers' own bytes that bound is generous.
constexpr double kMaxJpegRatio = 2048.0;
// Progressive JPEGs may hold any number of scans, each a pass over the whole image: a small
// file of many empty scans would take minutes (libjpeg-turbo's own tools cap them the same way).
constexpr int kMaxJpegScans = 500;

void checkSize(const std::string& name, long long width, long long height) {
  if (width < 1 || height < 1) throw IoError(name, "the image has no texels");
  if (width > kMaxImageSide || height > kMaxImageSide ||
      size_t(width) * size_t(height) > kMaxImageTexels)
    throw IoError(name, std::to_string(width) + " x " + std::to_string(height) +
                            " texels is too large (at most " + std::to_string(kMaxImageSide) +
                            " per side and 2^28 in all)");
}

// ---- PNG ----
// libpng reports errors by longjmp to the setjmp of the call in progress: each function below
// that calls into libpng sets its own and holds no object with a destructor across the calls;
// the C++ objects (the texel vector, the row pointers) live in decodePng between them.

struct PngSource {
  const uint8_t* bytes;
  size_t size, pos;
  char message[200];
};

void pngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > src->size - src->pos) png_error(png, "the file ends early");
  std::memcpy(out, src->bytes + src->pos, n);
  src->pos += n;
}

void pngError(png_structp png, png_const_charp msg) {
  auto* src = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(src->message, sizeof src->message, "%s", msg);
  png_longjmp(png, 1);
}
void pngWarning(png_structp, png_const_charp) {}

struct PngHeader {
  png_uint_32 width, height;
  int bitDepth, colorType, interlace;
  int channels, bytesPerChannel;
  size_t rowBytes;
};

bool pngReadHeader(png_structp png, png_infop info, PngHeader* h) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  png_get_IHDR(png, info, &h->width, &h->height, &h->bitDepth, &h->colorType, &h->interlace,
               nullptr, nullptr);
  return true;
}

bool pngSetTransforms(png_structp png, png_infop info, PngHeader* h) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (h->colorType == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (h->colorType == PNG_COLOR_TYPE_GRAY && h->bitDepth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (h->bitDepth == 16) {
    const uint16_t one = 1;
    uint8_t first;
    std::memcpy(&first, &one, 1);
    if (first == 1) png_set_swap(png);  // PNG is big-endian; Image holds native order
  }
  if (h->interlace != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
  png_read_update_info(png, info);
  h->channels = png_get_channels(png, info);
  h->bytesPerChannel = png_get_bit_depth(png, info) == 16 ? 2 : 1;
  h->rowBytes = png_get_rowbytes(png, info);
  return true;
}

bool pngReadRows(png_structp png, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

struct PngHandles {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngHandles() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

// ---- JPEG ----

struct JpegError {
  jpeg_error_mgr mgr;
  jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

void jpegErrorExit(j_common_ptr cinfo) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  (*cinfo->err->format_message)(cinfo, err->message);
  std::longjmp(err->jump, 1);
}
// Corrupt-data warnings: libjpeg goes on with what it has (missing data decodes grey).
void jpegMessage(j_common_ptr, int) {}

void jpegProgress(j_common_ptr cinfo) {
  auto* d = reinterpret_cast<j_decompress_ptr>(cinfo);
  if (d->input_scan_number > kMaxJpegScans) {
    auto* err = reinterpret_cast<JpegError*>(cinfo->err);
    std::snprintf(err->message, sizeof err->message, "more than %d progressive scans",
                  kMaxJpegScans);
    std::longjmp(err->jump, 1);
  }
}

bool jpegReadHeader(jpeg_decompress_struct* cinfo, JpegError* err, const uint8_t* bytes,
                    size_t size) {
  if (setjmp(err->jump)) return false;
  jpeg_create_decompress(cinfo);
  jpeg_mem_src(cinfo, bytes, static_cast<unsigned long>(size));
  jpeg_read_header(cinfo, TRUE);
  return true;
}

bool jpegStart(jpeg_decompress_struct* cinfo, JpegError* err) {
  if (setjmp(err->jump)) return false;
  cinfo->out_color_space = cinfo->jpeg_color_space == JCS_GRAYSCALE ? JCS_GRAYSCALE : JCS_RGB;
  jpeg_start_decompress(cinfo);
  return true;
}

bool jpegReadRows(jpeg_decompress_struct* cinfo, JpegError* err, uint8_t* data, size_t stride) {
  if (setjmp(err->jump)) return false;
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = data + size_t(cinfo->output_scanline) * stride;
    if (jpeg_read_scanlines(cinfo, &row, 1) != 1) return false;
  }
  jpeg_finish_decompress(cinfo);
  return true;
}

struct JpegHandle {
  jpeg_decompress_struct cinfo;
  bool created = false;
  ~JpegHandle() {
    if (created) jpeg_destroy_decompress(&cinfo);
  }
};

}  // namespace

bool isPng(const uint8_t* bytes, size_t size) {
  return size >= 8 && png_sig_cmp(const_cast<png_bytep>(bytes), 0, 8) == 0;
}

bool isJpeg(const uint8_t* bytes, size_t size) {
  return size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF;
}

DecodedImage decodePng(const uint8_t* bytes, size_t size, const std::string& name) {
  if (!isPng(bytes, size)) throw IoError(name, "not a PNG file");
  PngSource src{bytes, size, 0, "unknown error"};
  PngHandles h;
  h.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &src, pngError, pngWarning);
  if (!h.png) throw IoError(name, "cannot initialise libpng");
  h.info = png_create_info_struct(h.png);
  if (!h.info) throw IoError(name, "cannot initialise libpng");
  png_set_read_fn(h.png, &src, pngRead);
  // libpng's own limits as a second line: the header is checked below before any texel.
  png_set_user_limits(h.png, kMaxImageSide, kMaxImageSide);
  png_set_chunk_malloc_max(h.png, 8u << 20);
  png_set_chunk_cache_max(h.png, 1000);
  PngHeader hdr{};
  const auto fail = [&](const char* what) {
    throw IoError(name, std::string(what) + ": " + src.message);
  };
  if (!pngReadHeader(h.png, h.info, &hdr)) fail("invalid PNG header");
  checkSize(name, hdr.width, hdr.height);
  // The rows as stored (one filter byte each) must fit in what the file can decompress to.
  const int storedChannels = hdr.colorType == PNG_COLOR_TYPE_PALETTE ? 1
                             : hdr.colorType == PNG_COLOR_TYPE_GRAY  ? 1
                             : hdr.colorType == PNG_COLOR_TYPE_GRAY_ALPHA ? 2
                             : hdr.colorType == PNG_COLOR_TYPE_RGB        ? 3
                                                                          : 4;
  const double stored =
      (double(hdr.width) * storedChannels * hdr.bitDepth / 8.0 + 1.0) * double(hdr.height);
  if (stored > kMaxDeflateRatio * double(size) + 4096.0)
    throw IoError(name, std::to_string(hdr.width) + " x " + std::to_string(hdr.height) +
                            " texels cannot be held in a PNG file of " + std::to_string(size) +
                            " bytes (it is truncated or lies about its size)");
  if (!pngSetTransforms(h.png, h.info, &hdr)) fail("invalid PNG");
  if (hdr.channels < 1 || hdr.channels > 4 ||
      hdr.rowBytes != size_t(hdr.width) * hdr.channels * hdr.bytesPerChannel)
    throw IoError(name, "unsupported PNG pixel layout");
  DecodedImage img;
  img.width = int(hdr.width);
  img.height = int(hdr.height);
  img.channels = hdr.channels;
  img.bytesPerChannel = hdr.bytesPerChannel;
  img.data.resize(hdr.rowBytes * hdr.height);
  std::vector<png_bytep> rows(hdr.height);
  for (size_t y = 0; y < hdr.height; ++y) rows[y] = img.data.data() + y * hdr.rowBytes;
  if (!pngReadRows(h.png, rows.data())) fail("corrupt PNG data");
  return img;
}

DecodedImage decodeJpeg(const uint8_t* bytes, size_t size, const std::string& name) {
  if (!isJpeg(bytes, size)) throw IoError(name, "not a JPEG file");
  JpegError err{};
  std::snprintf(err.message, sizeof err.message, "unknown error");
  JpegHandle h;
  // Zeroed first, so that destroying it is safe however far jpeg_create_decompress got.
  std::memset(&h.cinfo, 0, sizeof h.cinfo);
  h.cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpegErrorExit;
  err.mgr.emit_message = jpegMessage;
  h.created = true;
  if (!jpegReadHeader(&h.cinfo, &err, bytes, size))
    throw IoError(name, std::string("invalid JPEG header: ") + err.message);
  checkSize(name, h.cinfo.image_width, h.cinfo.image_height);
  if (h.cinfo.jpeg_color_space == JCS_CMYK || h.cinfo.jpeg_color_space == JCS_YCCK)
    throw IoError(name, "CMYK JPEGs are not supported");
  const int channels = h.cinfo.jpeg_color_space == JCS_GRAYSCALE ? 1 : 3;
  const double out = double(h.cinfo.image_width) * h.cinfo.image_height * channels;
  if (out > kMaxJpegRatio * double(size) + 65536.0)
    throw IoError(name, std::to_string(h.cinfo.image_width) + " x " +
                            std::to_string(h.cinfo.image_height) +
                            " texels cannot be held in a JPEG file of " + std::to_string(size) +
                            " bytes (it is truncated or lies about its size)");
  jpeg_progress_mgr progress{};
  progress.progress_monitor = jpegProgress;
  h.cinfo.progress = &progress;
  if (!jpegStart(&h.cinfo, &err)) throw IoError(name, std::string("invalid JPEG: ") + err.message);
  if (int(h.cinfo.output_components) != channels || h.cinfo.output_width != h.cinfo.image_width ||
      h.cinfo.output_height != h.cinfo.image_height)
    throw IoError(name, "unsupported JPEG layout");
  DecodedImage img;
  img.width = int(h.cinfo.output_width);
  img.height = int(h.cinfo.output_height);
  img.channels = channels;
  img.bytesPerChannel = 1;
  const size_t stride = size_t(img.width) * channels;
  img.data.resize(stride * img.height);
  if (!jpegReadRows(&h.cinfo, &err, img.data.data(), stride))
    throw IoError(name, std::string("corrupt JPEG data: ") + err.message);
  return img;
}

DecodedImage decodeImage(const uint8_t* bytes, size_t size, const std::string& name) {
  if (isPng(bytes, size)) return decodePng(bytes, size, name);
  if (isJpeg(bytes, size)) return decodeJpeg(bytes, size, name);
  throw IoError(name, "not a PNG or JPEG image (the formats glTF allows)");
}

}  // namespace paprsek
