#pragma once
/// @file
/// What the module runs inside every solve: Ctrl-C and the caller's progress callback.
///
/// Solves run with the GIL released. After every iteration the solver calls the hook, which
/// takes the GIL, checks for a pending signal (Ctrl-C raises KeyboardInterrupt there) and calls
/// the caller's callback, if any, with the iteration's record as a dict. Without a callback it
/// does so at most every 20 ms, so that a busy Python thread elsewhere, which can hold the GIL
/// for its switch interval (5 ms), does not stall every iteration. A callback that returns
/// False (any false value but None) stops the solve (termination "user_abort"); one that raises,
/// or a signal, stops it too, and the exception is raised again once the solve has returned, so
/// nothing it holds is leaked and the objective stays usable.

#include <nlohmann/json_fwd.hpp>
#include <pybind11/pybind11.h>

#include <chrono>
#include <exception>
#include <functional>
#include <memory>

namespace dd_opt::python {

namespace py = pybind11;

class IterationHook {
 public:
  /// `callback`: None or a callable taking one dict.
  explicit IterationHook(py::object callback);
  ~IterationHook();
  IterationHook(const IterationHook&) = delete;
  IterationHook& operator=(const IterationHook&) = delete;

  /// Called by the solver, without the GIL: false ends the solve. `record` builds the dict's
  /// content (it is called only when there is a callback).
  bool operator()(const std::function<nlohmann::json()>& record);

  /// With the GIL held, after the solve: raises the exception the callback or a signal raised.
  void raise_pending();

 private:
  py::object callback_;
  std::unique_ptr<py::error_already_set> pending_;  ///< raised by the callback or a signal
  std::exception_ptr pending_cpp_;                   ///< thrown while building the record
  std::chrono::steady_clock::time_point last_check_{};
};

}  // namespace dd_opt::python
