// The library's logger (modules/log.hpp) routed to Python's `logging` module, logger
// "sharpmesh" (docs/python.md, "Logging").
//
// The library may log from any thread, also while the calling thread has released the GIL
// and waits for TBB workers, so the sink never waits for the GIL: a message is queued, and
// the queue is emitted to Python whenever a thread that holds the GIL logs or calls
// drain_logs() (the module does after every call into the library and from its progress
// observer). No Python object is kept by the sink, so it outlives the interpreter safely.
#pragma once

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace sharpmesh::python {

// Replaces the library's logger by one whose sink queues for Python (once, at import).
void install_log_bridge();

// Sets the library logger's level from the effective level of logging.getLogger("sharpmesh"),
// so messages Python would discard are not even formatted. GIL held.
void sync_log_level();

// Emits the queued messages through logging.getLogger("sharpmesh"). GIL held.
void drain_logs();

// Stops emitting (registered with atexit: after it, queued messages are dropped).
void stop_log_bridge();

}  // namespace sharpmesh::python
