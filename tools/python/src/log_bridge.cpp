#include "log_bridge.hpp"

#include "sharpmesh/modules/log.hpp"

#include <spdlog/sinks/sink.h>

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

namespace py = pybind11;

namespace sharpmesh::python {
namespace {

// Python's numeric levels of spdlog's (logging has no TRACE: 5, below DEBUG's 10).
int python_level(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::trace: return 5;
    case spdlog::level::debug: return 10;
    case spdlog::level::info: return 20;
    case spdlog::level::warn: return 30;
    case spdlog::level::err: return 40;
    case spdlog::level::critical: return 50;
    default: return 0;
  }
}

spdlog::level::level_enum spdlog_level(int python) {
  if (python <= 5) return spdlog::level::trace;
  if (python <= 10) return spdlog::level::debug;
  if (python <= 20) return spdlog::level::info;
  if (python <= 30) return spdlog::level::warn;
  if (python <= 40) return spdlog::level::err;
  if (python <= 50) return spdlog::level::critical;
  return spdlog::level::off;
}

// A long run that never reaches a drain point keeps at most this many messages (the
// newest are dropped beyond it, and a note says how many).
constexpr std::size_t kMaxQueued = 10000;

class QueueSink final : public spdlog::sinks::sink {
 public:
  void log(const spdlog::details::log_msg& msg) override {
    {
      std::lock_guard lock(mutex_);
      if (queue_.size() < kMaxQueued)
        queue_.emplace_back(msg.level, std::string(msg.payload.data(), msg.payload.size()));
      else
        ++dropped_;
    }
    // A thread holding the GIL emits at once (reading a file, building a PLC before the
    // GIL is released); others leave it to the next drain point.
    if (!stopped_ && Py_IsInitialized() && PyGILState_Check()) drain();
  }
  void flush() override {}
  void set_pattern(const std::string&) override {}
  void set_formatter(std::unique_ptr<spdlog::formatter>) override {}

  void drain() {
    std::deque<std::pair<spdlog::level::level_enum, std::string>> items;
    std::size_t dropped = 0;
    {
      std::lock_guard lock(mutex_);
      items.swap(queue_);
      std::swap(dropped, dropped_);
    }
    if (stopped_ || items.empty()) return;
    try {
      py::object log = py::module_::import("logging").attr("getLogger")("sharpmesh").attr("log");
      for (const auto& [level, text] : items) log(python_level(level), text);
      if (dropped)
        log(30, std::to_string(dropped) + " log messages dropped (more than " +
                    std::to_string(kMaxQueued) + " queued)");
    } catch (py::error_already_set& e) {
      e.discard_as_unraisable("sharpmesh log bridge");
    }
  }

  void stop() { stopped_ = true; }

 private:
  std::mutex mutex_;
  std::deque<std::pair<spdlog::level::level_enum, std::string>> queue_;
  std::size_t dropped_ = 0;
  std::atomic<bool> stopped_{false};
};

std::shared_ptr<QueueSink>& the_sink() {
  static std::shared_ptr<QueueSink> sink;
  return sink;
}

}  // namespace

void install_log_bridge() {
  if (the_sink()) return;
  the_sink() = std::make_shared<QueueSink>();
  auto l = std::make_shared<spdlog::logger>("sharpmesh", the_sink());
  l->set_level(spdlog::level::warn);
  l->flush_on(spdlog::level::off);
  set_logger(std::move(l));
}

void sync_log_level() {
  int level = 30;
  try {
    level = py::module_::import("logging")
                .attr("getLogger")("sharpmesh")
                .attr("getEffectiveLevel")()
                .cast<int>();
  } catch (py::error_already_set& e) {
    e.discard_as_unraisable("sharpmesh log level");
  }
  logger()->set_level(spdlog_level(level));
}

void drain_logs() {
  if (the_sink()) the_sink()->drain();
}

void stop_log_bridge() {
  if (the_sink()) the_sink()->stop();
}

}  // namespace sharpmesh::python
