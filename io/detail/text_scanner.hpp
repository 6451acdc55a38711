// A line-aware tokenizer shared by the text readers (.poly, .smesh, .node, .off, .obj,
// ASCII .stl, Medit .mesh). Every failure is an InputError naming the file and the line.
#pragma once

#include "sharpmesh/modules/errors.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace sharpmesh::detail {

// A file opened for reading. Only a regular file is accepted: a FIFO with no writer would
// block forever, and a directory, device or socket is no input. InputError(path, 0, ...)
// when the file cannot be opened or read.
class InputFile {
 public:
  explicit InputFile(const std::string& path);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& path() const { return path_; }
  std::size_t size() const { return size_; }  // when opened
  // Reads up to n bytes at the current position; 0 at the end of the file.
  std::size_t read(char* buffer, std::size_t n);
  // The first n bytes (fewer for a shorter file), without moving the position.
  std::string head(std::size_t n) const;

 private:
  int fd_ = -1;
  std::string path_;
  std::size_t size_ = 0;
};

// Reads a whole file into memory; InputError(path, 0, ...) when it cannot be read.
std::string read_whole_file(const std::string& path);

// How many items to reserve for a count read from a file whose items take at least
// `min_bytes_per_item` bytes each: never more than the file could hold, so a bogus count
// cannot cause a huge allocation.
std::size_t capped_reserve(std::uint64_t count, std::size_t file_size,
                           std::size_t min_bytes_per_item);

// Splits text into lines and whitespace-separated tokens. A `comment` character starts a
// comment running to the end of its line ('\n': no comments); '\r' counts as white space
// (CRLF files).
// The scanner works record by record: next_record() moves to the next line that holds a
// token; token()/real()/integer() take tokens from the current line only, and the
// *_continued forms move on to following lines when the current one is used up (for
// long index lists that TetGen and OFF writers wrap).
//
// A scanner over an InputFile streams it: it holds the current line and a read-ahead chunk,
// not the whole file, so a large input costs no more memory than what is parsed from it.
// A string_view it returns (token, peek) is valid until it moves to another line
// (next_record, expect_record, the *_continued forms).
class TextScanner {
 public:
  TextScanner(std::string_view text, std::string file, char comment = '#');
  explicit TextScanner(InputFile& source, char comment = '#');

  const std::string& file() const { return file_; }
  std::size_t size() const { return size_; }  // of the whole text or file
  int line() const { return line_; }  // 1-based line of the current record (0 before any)

  // Moves to the next line holding a token; false (and line() unchanged) at end of text.
  bool next_record();
  // Moves to the next record or fails with "unexpected end of file, expected <what>".
  void expect_record(std::string_view what);
  // True when the current line has another token.
  bool has_token();
  // Looks at the next token of the current line without taking it (empty if none).
  std::string_view peek();

  std::string_view token(std::string_view what);
  std::string_view token_continued(std::string_view what);
  double real(std::string_view what);  // finite double
  double real_continued(std::string_view what);
  std::int64_t integer(std::string_view what);
  std::int64_t integer_continued(std::string_view what);

  // Parses a token (taken from this scanner) as a finite double / an integer, failing
  // with the scanner's file and line.
  double parse_real(std::string_view token, std::string_view what) const;
  std::int64_t parse_integer(std::string_view token, std::string_view what) const;

  [[noreturn]] void fail(const std::string& message) const;

 private:
  void skip_blanks();  // within the current line, including a trailing comment
  bool at_line_end();
  // Streaming: makes the line from pos_ to its '\n' (or the end of the file) be in text_.
  void ensure_line();

  InputFile* source_ = nullptr;
  std::string buffer_;     // streaming: the text_ window
  std::size_t scanned_ = 0;  // streaming: buffer_ holds no '\n' in [pos_, scanned_)
  bool source_done_ = true;
  std::size_t size_ = 0;
  std::string_view text_;
  std::string file_;
  char comment_;
  std::size_t pos_ = 0;    // read position (inside the current line, or at a line start)
  int line_ = 0;           // line of the current record
  int pos_line_ = 1;       // line that pos_ is on
  bool in_record_ = false;  // pos_ is inside the current record's line
};

// A token shown in an error message: at most 24 characters, non-printables escaped.
std::string quote_token(std::string_view token);

// Parses a finite double / a decimal integer (an optional sign, no trailing characters).
bool parse_finite_double(std::string_view token, double& value);
bool parse_int64(std::string_view token, std::int64_t& value);

}  // namespace sharpmesh::detail
