// Internal to the writers (not installed): a buffered text sink for large ASCII mesh
// files, with exact number formatting.
#pragma once

#include <charconv>
#include <cstdint>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace sharpmesh::detail {

// Thrown by the writers' buffered sinks when the stream they write to has failed. When
// the stream is a file of write_file_atomically, the WriteSet (io/detail/write_set.hpp)
// lets that function report the OS error with the file name instead.
class StreamFailed : public std::runtime_error {
 public:
  StreamFailed() : std::runtime_error("write error on output stream") {}
};

// Appends to an internal buffer and hands it to the stream in large chunks. Doubles are
// written in the shortest form that reads back to the same value (std::to_chars, at most
// 17 significant digits), so coordinates round-trip bit-exactly through any correctly
// rounding reader (strtod, iostreams, numpy, gmsh, meshio).
class TextOut {
 public:
  explicit TextOut(std::ostream& os) : os_(os) { buf_.reserve(kChunk + 256); }
  TextOut(const TextOut&) = delete;
  TextOut& operator=(const TextOut&) = delete;
  ~TextOut() = default;  // call flush(); a destructor must not throw

  TextOut& operator<<(std::string_view s) {
    buf_.append(s);
    maybe_flush();
    return *this;
  }
  TextOut& operator<<(char c) {
    buf_.push_back(c);
    maybe_flush();
    return *this;
  }
  TextOut& operator<<(double x) { return number(x); }
  TextOut& operator<<(int x) { return number(x); }
  TextOut& operator<<(long x) { return number(x); }
  TextOut& operator<<(long long x) { return number(x); }
  TextOut& operator<<(unsigned x) { return number(x); }
  TextOut& operator<<(unsigned long x) { return number(x); }
  TextOut& operator<<(unsigned long long x) { return number(x); }

  // Writes the buffer to the stream; throws StreamFailed if the stream has failed.
  void flush() {
    if (!buf_.empty()) os_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    buf_.clear();
    if (!os_) throw StreamFailed();
  }

 private:
  static constexpr std::size_t kChunk = std::size_t(1) << 16;
  static constexpr std::size_t kNumberRoom = 32;  // longest double or integer: 24 chars

  template <class T>
  TextOut& number(T x) {
    const std::size_t at = buf_.size();
    buf_.resize(at + kNumberRoom);  // within the reserved capacity
    const auto r = std::to_chars(buf_.data() + at, buf_.data() + buf_.size(), x);
    if (r.ec != std::errc()) throw std::runtime_error("number formatting failed");
    buf_.resize(static_cast<std::size_t>(r.ptr - buf_.data()));
    maybe_flush();
    return *this;
  }
  void maybe_flush() {
    if (buf_.size() >= kChunk) flush();
  }

  std::ostream& os_;
  std::string buf_;
};

}  // namespace sharpmesh::detail
