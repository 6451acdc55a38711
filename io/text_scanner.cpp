#include "sharpmesh/io/detail/text_scanner.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace sharpmesh::detail {

InputFile::InputFile(const std::string& path) : path_(path) {
  // O_NONBLOCK: opening a FIFO with no writer would otherwise wait for one forever.
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) throw InputError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int err = errno;
    ::close(fd_);
    throw InputError(path, 0, std::string("cannot read file: ") + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw InputError(path, 0,
                     S_ISDIR(st.st_mode)
                         ? std::string("cannot read file: it is a directory")
                         : std::string("cannot read file: it is not a regular file (") +
                               (S_ISFIFO(st.st_mode) ? "a FIFO" : S_ISSOCK(st.st_mode) ? "a socket"
                                                                                    : "a device") +
                               "); give a file on disk");
  }
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
  size_ = static_cast<std::size_t>(st.st_size);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t InputFile::read(char* buffer, std::size_t n) {
  for (;;) {
    const ssize_t got = ::read(fd_, buffer, n);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno == EINTR) continue;
    throw InputError(path_, 0, std::string("cannot read file: ") + std::strerror(errno));
  }
}

std::string InputFile::head(std::size_t n) const {
  std::string out(n, '\0');
  std::size_t have = 0;
  while (have < n) {
    const ssize_t got = ::pread(fd_, out.data() + have, n - have, static_cast<off_t>(have));
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      throw InputError(path_, 0, std::string("cannot read file: ") + std::strerror(errno));
    }
    have += static_cast<std::size_t>(got);
  }
  out.resize(have);
  return out;
}

std::string read_whole_file(const std::string& path) {
  InputFile file(path);
  std::string data;
  data.reserve(file.size());
  char buffer[1 << 16];
  while (const std::size_t n = file.read(buffer, sizeof buffer)) data.append(buffer, n);
  return data;
}

std::size_t capped_reserve(std::uint64_t count, std::size_t file_size,
                           std::size_t min_bytes_per_item) {
  const std::uint64_t cap = file_size / std::max<std::size_t>(min_bytes_per_item, 1) + 1;
  return static_cast<std::size_t>(std::min(count, cap));
}

std::string quote_token(std::string_view token) {
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(token.size(), 24);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  if (token.size() > n) out += "...";
  return out + "'";
}

bool parse_finite_double(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty() || token.front() == '+') return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value, std::chars_format::general);
  return ec == std::errc() && ptr == end && std::isfinite(value);
}

bool parse_int64(std::string_view token, std::int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty() || token.front() == '+') return false;
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  return ec == std::errc() && ptr == end;
}

TextScanner::TextScanner(std::string_view text, std::string file, char comment)
    : size_(text.size()), text_(text), file_(std::move(file)), comment_(comment) {}

TextScanner::TextScanner(InputFile& source, char comment)
    : source_(&source),
      source_done_(false),
      size_(source.size()),
      file_(source.path()),
      comment_(comment) {}

void TextScanner::ensure_line() {
  if (source_done_) return;
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  for (;;) {
    const std::size_t from = std::max(pos_, scanned_);
    if (from < buffer_.size() &&
        std::memchr(buffer_.data() + from, '\n', buffer_.size() - from) != nullptr)
      return;
    scanned_ = buffer_.size();
    // Drop what lies before the current line, then read on.
    buffer_.erase(0, pos_);
    scanned_ -= pos_;
    pos_ = 0;
    const std::size_t old_size = buffer_.size();
    buffer_.resize(old_size + kChunk);
    const std::size_t got = source_->read(buffer_.data() + old_size, kChunk);
    buffer_.resize(old_size + got);
    text_ = buffer_;
    if (got == 0) {
      source_done_ = true;
      return;
    }
  }
}

void TextScanner::fail(const std::string& message) const {
  throw InputError(file_, line_, message);
}

namespace {
bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }
}  // namespace

void TextScanner::skip_blanks() {
  while (pos_ < text_.size() && is_blank(text_[pos_])) ++pos_;
  if (pos_ < text_.size() && text_[pos_] == comment_) {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
}

bool TextScanner::at_line_end() {
  skip_blanks();
  return pos_ >= text_.size() || text_[pos_] == '\n';
}

bool TextScanner::next_record() {
  if (in_record_) {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    in_record_ = false;
  }
  for (;;) {
    ensure_line();
    skip_blanks();
    if (pos_ >= text_.size()) return false;
    if (text_[pos_] == '\n') {
      ++pos_;
      ++pos_line_;
      continue;
    }
    line_ = pos_line_;
    in_record_ = true;
    return true;
  }
}

void TextScanner::expect_record(std::string_view what) {
  if (!next_record()) fail("unexpected end of file, expected " + std::string(what));
}

bool TextScanner::has_token() { return in_record_ && !at_line_end(); }

std::string_view TextScanner::peek() {
  if (!has_token()) return {};
  std::size_t end = pos_;
  while (end < text_.size() && !is_blank(text_[end]) && text_[end] != '\n' &&
         text_[end] != comment_) {
    ++end;
  }
  return text_.substr(pos_, end - pos_);
}

std::string_view TextScanner::token(std::string_view what) {
  if (!has_token()) fail("expected " + std::string(what) + " before the end of the line");
  const std::string_view t = peek();
  pos_ += t.size();
  return t;
}

std::string_view TextScanner::token_continued(std::string_view what) {
  if (!has_token()) {
    if (!next_record()) fail("unexpected end of file, expected " + std::string(what));
  }
  return token(what);
}

double TextScanner::parse_real(std::string_view t, std::string_view what) const {
  double value = 0;
  if (!parse_finite_double(t, value)) {
    fail("expected " + std::string(what) + " (a finite number), found " + quote_token(t));
  }
  return value;
}

std::int64_t TextScanner::parse_integer(std::string_view t, std::string_view what) const {
  std::int64_t value = 0;
  if (!parse_int64(t, value)) {
    fail("expected " + std::string(what) + " (an integer), found " + quote_token(t));
  }
  return value;
}

double TextScanner::real(std::string_view what) { return parse_real(token(what), what); }
double TextScanner::real_continued(std::string_view what) {
  return parse_real(token_continued(what), what);
}
std::int64_t TextScanner::integer(std::string_view what) {
  return parse_integer(token(what), what);
}
std::int64_t TextScanner::integer_continued(std::string_view what) {
  return parse_integer(token_continued(what), what);
}

}  // namespace sharpmesh::detail
