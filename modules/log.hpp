// The library's own logger. sharpmesh never writes to stdout or to spdlog's default
// logger; an embedding program may replace this logger with its own sink.
#pragma once

#include <spdlog/spdlog.h>

#include <memory>

namespace sharpmesh {

// The logger every part of the library logs through ("sharpmesh", stderr, level info).
// Returned by shared pointer so that a concurrent set_logger() cannot pull it away.
std::shared_ptr<spdlog::logger> logger();

// Replaces the library's logger (for example with one writing to the host's sink).
void set_logger(std::shared_ptr<spdlog::logger> logger);

}  // namespace sharpmesh
