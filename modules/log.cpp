#include "sharpmesh/modules/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <mutex>

namespace sharpmesh {
namespace {

std::shared_ptr<spdlog::logger>& slot() {
  static std::shared_ptr<spdlog::logger> instance = [] {
    auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    auto l = std::make_shared<spdlog::logger>("sharpmesh", std::move(sink));
    l->set_level(spdlog::level::info);
    l->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
    return l;
  }();
  return instance;
}

std::mutex& slot_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

std::shared_ptr<spdlog::logger> logger() {
  std::lock_guard lock(slot_mutex());
  return slot();
}

void set_logger(std::shared_ptr<spdlog::logger> l) {
  if (!l) return;
  std::lock_guard lock(slot_mutex());
  slot() = std::move(l);
}

}  // namespace sharpmesh
