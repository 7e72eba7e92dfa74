#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <sstream>

#include "io/io_error.h"

namespace paprsek {

namespace {

std::string temporaryName(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  // A hidden name in the same folder (rename must not cross file systems), short enough for
  // any destination name the file system accepts.
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = path.substr(dir.size()).substr(0, 200);
  return dir + "." + name + ".tmp." + std::to_string(::getpid()) + "." +
         std::to_string(counter.fetch_add(1));
}

constexpr size_t kBufferBytes = size_t(1) << 20;

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), tmp_(temporaryName(path_)) {
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(path_, std::string("cannot create file: ") + std::strerror(errno));
  buf_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::fail(const std::string& what, int error) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  ::unlink(tmp_.c_str());
  throw IoError(path_, what + ": " + std::strerror(error));
}

void AtomicFile::flushBuffer() {
  const char* p = buf_.data();
  size_t left = buf_.size();
  off_t at = off_t(bufStart_);
  while (left > 0) {
    const ssize_t n = ::pwrite(fd_, p, left, at);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    p += n;
    at += n;
    left -= size_t(n);
  }
  buf_.clear();
  bufStart_ = pos_;
}

void AtomicFile::write(const char* data, size_t size) {
  if (fd_ < 0) throw IoError(path_, "write after the file was closed");
  if (pos_ != bufStart_ + buf_.size()) flushBuffer();
  if (buf_.empty()) bufStart_ = pos_;
  if (buf_.size() + size > kBufferBytes) {
    flushBuffer();
    bufStart_ = pos_;
  }
  if (size >= kBufferBytes) {
    buf_.assign(data, size);
    pos_ += size;
    flushBuffer();
  } else {
    buf_.append(data, size);
    pos_ += size;
  }
  size_ = std::max(size_, pos_);
}

void AtomicFile::seek(uint64_t offset) {
  if (fd_ < 0) throw IoError(path_, "seek after the file was closed");
  flushBuffer();
  pos_ = bufStart_ = offset;
}

void AtomicFile::commit() {
  if (fd_ < 0) throw IoError(path_, "commit after the file was closed");
  flushBuffer();
  if (::fsync(fd_) != 0 && errno != EINVAL) fail("flush failed", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    throw IoError(path_, std::string("close failed: ") + std::strerror(e));
  }
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp_.c_str());
    throw IoError(path_, std::string("cannot replace file: ") + std::strerror(e));
  }
}

void writeFileAtomic(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes.data(), bytes.size());
  f.commit();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path, "read failed");
  return ss.str();
}

}  // namespace paprsek
