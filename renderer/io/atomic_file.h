// Writes a whole file or nothing: the bytes go to a temporary file in the same folder, which is
// flushed and then renamed over the destination. A crash or a full disk leaves the old file (or
// no file), never half a file.
#pragma once

#include <string>
#include <cstdint>
#include <string_view>

namespace paprsek {

/// Throws IoError naming `path` and the reason (folder missing, not writable, disk full...).
void writeFileAtomic(const std::string& path, std::string_view bytes);

/// The same, streamed: write() appends to the temporary file, commit() flushes it and renames
/// it over `path`; destroyed uncommitted, it removes the temporary file. Throws IoError.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const char* data, size_t size);
  /// Moves the write position (for formats that patch an offset table at the end).
  void seek(uint64_t offset);
  uint64_t position() const { return pos_; }
  uint64_t size() const { return size_; }
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flushBuffer();
  [[noreturn]] void fail(const std::string& what, int error);
  std::string path_, tmp_;
  int fd_ = -1;
  std::string buf_;          ///< pending bytes at buf_start_
  uint64_t bufStart_ = 0;
  uint64_t pos_ = 0, size_ = 0;
};

/// Reads a whole file; throws IoError.
std::string readFile(const std::string& path);

}  // namespace paprsek
