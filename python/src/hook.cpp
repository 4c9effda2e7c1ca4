#include "hook.hpp"

#include "arrays.hpp"

#include <nlohmann/json.hpp>

#include <utility>

namespace dd_opt::python {

IterationHook::IterationHook(py::object callback) : callback_(std::move(callback)) {
  if (!callback_.is_none() && !PyCallable_Check(callback_.ptr()))
    throw py::type_error("callback must be callable or None, got " +
                         py::str(callback_.get_type().attr("__name__")).cast<std::string>());
}

IterationHook::~IterationHook() {
  // The pending exception holds Python objects: released with the GIL (the hook lives in a
  // binding function, which holds it when the hook goes out of scope).
  pending_.reset();
}

bool IterationHook::operator()(const std::function<nlohmann::json()>& record) {
  if (callback_.is_none()) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_check_ < std::chrono::milliseconds(20)) return true;
    last_check_ = now;
  }
  py::gil_scoped_acquire gil;
  if (pending_ || pending_cpp_) return false;
  if (PyErr_CheckSignals() != 0) {
    pending_ = std::make_unique<py::error_already_set>();
    return false;
  }
  if (callback_.is_none()) return true;
  try {
    const py::object result = callback_(to_python(record()));
    if (result.is_none()) return true;
    const int truth = PyObject_IsTrue(result.ptr());
    if (truth < 0) throw py::error_already_set();
    return truth != 0;
  } catch (py::error_already_set& e) {
    pending_ = std::make_unique<py::error_already_set>(std::move(e));
    return false;
  } catch (...) {
    pending_cpp_ = std::current_exception();
    return false;
  }
}

void IterationHook::raise_pending() {
  if (pending_cpp_) std::rethrow_exception(std::exchange(pending_cpp_, nullptr));
  if (!pending_) return;
  std::unique_ptr<py::error_already_set> e = std::move(pending_);
  throw std::move(*e);
}

}  // namespace dd_opt::python
