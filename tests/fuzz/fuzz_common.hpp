// Shared part of the reader fuzz targets: the library logger is silenced, and only
// InputError may leave a reader (anything else — another exception, a crash, a sanitizer
// report, a hang — is a finding).
#pragma once

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sharpmesh::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

template <class Read>
int run(const std::uint8_t* data, std::size_t size, Read read) {
  try {
    read(as_text(data, size));
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace sharpmesh::fuzz

// Defined here, so include this header from exactly one file per fuzz target.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  sharpmesh::logger()->set_level(spdlog::level::off);
  return 0;
}
