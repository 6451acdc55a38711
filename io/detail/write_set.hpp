// Internal to the writers (not installed): writing a set of files that belong together
// (PREFIX.node/.ele/.face/.edge, or every format write_mesh was asked for) so that a
// failure replaces none of them.
//
// Every file goes through write_file_atomically (io/atomic_file.hpp). The calls are
// nested: the body of file k writes file k's content, flushes it, and only then starts
// file k+1, so the content of every file is on disk in its temporary file before the
// first rename; the renames then happen from the last file back to the first. A failure
// while producing or writing any content therefore leaves every target as it was, with no
// temporary left behind. SIGINT, SIGTERM and SIGHUP are blocked from the moment every
// content is written until the last rename, so a signal never leaves a mixed set: it
// comes before (nothing replaced, the handler removes the temporaries) or after (every
// file replaced). Only a failure of the final sync, close or rename of file k after
// files k+1.. were renamed can leave a mixed set (the error still propagates); targets
// that are directories are refused before anything is written, which removes the one
// such failure that is foreseeable.
#pragma once

#include "sharpmesh/io/atomic_file.hpp"
#include "sharpmesh/io/detail/text_out.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

namespace sharpmesh::detail {

class WriteSet {
 public:
  using Body = std::function<void(std::ostream&)>;

  // Adds a file; a path added before is an error (std::invalid_argument).
  void add(std::string path, Body body) {
    for (const auto& f : files_)
      if (f.path == path) throw std::invalid_argument("file " + path + " written twice");
    files_.push_back({std::move(path), std::move(body)});
  }

  std::vector<std::string> paths() const {
    std::vector<std::string> p;
    for (const auto& f : files_) p.push_back(f.path);
    return p;
  }

  // Writes every file (see the header comment) and returns their paths in the order
  // added. Throws std::system_error (a std::runtime_error) naming the file and the OS
  // error when a file cannot be written, or whatever a body throws.
  std::vector<std::string> commit() const {
    for (const auto& f : files_) {
      std::error_code ec;
      if (std::filesystem::is_directory(f.path, ec))
        throw std::system_error(std::make_error_code(std::errc::is_a_directory),
                                "cannot write " + f.path);
    }
    // Set once every content is in its temporary, cleared when the last rename is done
    // (or failed): a terminating signal waits for the whole sequence of renames.
    struct Unblock {
      const WriteSet& set;
      ~Unblock() { set.blocked_.reset(); }
    } unblock{*this};
    commit_from(0);
    return paths();
  }

 private:
  struct File {
    std::string path;
    Body body;
  };

  void commit_from(std::size_t k) const {
    if (k == files_.size()) {
      blocked_.emplace();
      return;
    }
    write_file_atomically(files_[k].path, [this, k](std::ostream& os) {
      try {
        files_[k].body(os);
      } catch (const StreamFailed&) {
        return;  // write_file_atomically reports the OS error, naming the file
      }
      os.flush();
      if (!os) return;  // likewise
      commit_from(k + 1);
    });
  }

  std::vector<File> files_;
  mutable std::optional<TerminatingSignalsBlocked> blocked_;
};

}  // namespace sharpmesh::detail
