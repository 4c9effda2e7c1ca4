#include "arrays.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>

namespace dd_opt::python {

namespace {

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    if (k > 0) s += ", ";
    s += std::to_string(a.shape(k));
  }
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

std::string expected_shape(int ndim, Eigen::Index rows, Eigen::Index cols) {
  auto dim = [](Eigen::Index v, const char* any) { return v < 0 ? std::string(any) : std::to_string(v); };
  return ndim == 1 ? "(" + dim(rows, "n") + ",)" : "(" + dim(rows, "n") + ", " + dim(cols, "k") + ")";
}

/// `handle` as an array of `ndim` dimensions and the given shape, contiguous, of a float64
/// (`real`) or an integer dtype.
py::array checked(py::handle handle, const std::string& name, bool real, int ndim, Eigen::Index rows,
                  Eigen::Index cols) {
  if (!py::isinstance<py::array>(handle))
    throw py::type_error(name + " must be a NumPy array, got " +
                         py::str(handle.get_type().attr("__name__")).cast<std::string>());
  auto a = py::reinterpret_borrow<py::array>(handle);
  const char kind = a.dtype().kind();
  const std::string dtype = py::str(a.dtype()).cast<std::string>();
  if (real && !(kind == 'f' && a.itemsize() == 8))
    throw py::type_error(name + " must have dtype float64, got " + dtype);
  if (!real && kind != 'i' && kind != 'u') throw py::type_error(name + " must have an integer dtype, got " + dtype);
  const bool shape_ok = a.ndim() == ndim && (rows < 0 || a.shape(0) == rows) && (ndim == 1 || cols < 0 || a.shape(1) == cols);
  if (!shape_ok)
    throw py::value_error(name + " must have shape " + expected_shape(ndim, rows, cols) + ", got " + shape_text(a));
  if (!(a.flags() & (py::array::c_style | py::array::f_style)))
    throw py::value_error(name + " must be contiguous (pass numpy.ascontiguousarray(" + name + "))");
  // Entries are read through typed pointers: a byte-swapped or unaligned array (a view of a
  // file's bytes, say) is converted once to the native, aligned form.
  if (!a.dtype().attr("isnative").cast<bool>() || !a.attr("flags").attr("aligned").cast<bool>())
    return a.attr("astype")(a.dtype().attr("newbyteorder")("="));
  return a;
}

/// Entry (i, j) of a contiguous 2D (or 1D, j = 0) array of element type T.
template <class T>
struct Reader {
  const T* data;
  py::ssize_t rows, cols;
  bool row_major;
  T operator()(py::ssize_t i, py::ssize_t j) const { return row_major ? data[i * cols + j] : data[j * rows + i]; }
};

template <class T>
Reader<T> reader(const py::array& a) {
  const py::ssize_t cols = a.ndim() == 2 ? a.shape(1) : 1;
  return {static_cast<const T*>(a.data()), a.shape(0), cols, (a.flags() & py::array::c_style) != 0};
}

template <class Out, class F>
void for_each_entry(const py::array& a, F&& f) {
  const py::ssize_t rows = a.shape(0), cols = a.ndim() == 2 ? a.shape(1) : 1;
  auto run = [&](auto r) {
    for (py::ssize_t j = 0; j < cols; ++j)
      for (py::ssize_t i = 0; i < rows; ++i) f(i, j, r(i, j));
  };
  switch (a.dtype().kind() == 'f' ? 'f' : a.dtype().kind() == 'i' ? static_cast<char>('0' + a.itemsize()) : 'u') {
    case 'f': run(reader<double>(a)); break;
    case '8': run(reader<std::int64_t>(a)); break;
    case '4': run(reader<std::int32_t>(a)); break;
    default: {
      // Other integer widths and unsigned types: converted once to int64.
      const py::array converted = a.attr("astype")("int64");
      run(reader<std::int64_t>(converted));
    }
  }
}

/// Every entry of a float64 array, checked finite, stored by `store(i, j, value)`.
template <class Store>
void real_entries(const py::array& a, const std::string& name, Store&& store) {
  for_each_entry<double>(a, [&](py::ssize_t i, py::ssize_t j, double v) {
    if (!std::isfinite(v))
      throw py::value_error(name + " must be finite, got " + std::to_string(v) + " at " +
                            (a.ndim() == 2 ? "[" + std::to_string(i) + ", " + std::to_string(j) + "]"
                                           : "[" + std::to_string(i) + "]"));
    store(i, j, v);
  });
}

Eigen::MatrixXd real_entries(const py::array& a, const std::string& name) {
  Eigen::MatrixXd out(a.shape(0), a.ndim() == 2 ? a.shape(1) : 1);
  real_entries(a, name, [&](py::ssize_t i, py::ssize_t j, double v) { out(i, j) = v; });
  return out;
}

template <class Store>
void index_entries(const py::array& a, const std::string& name, Index bound, Store&& store) {
  for_each_entry<std::int64_t>(a, [&](py::ssize_t i, py::ssize_t j, auto v) {
    if (v < 0 || static_cast<std::int64_t>(v) >= static_cast<std::int64_t>(bound))
      throw py::value_error(name + (a.ndim() == 2 ? "[" + std::to_string(i) + ", " + std::to_string(j) + "]"
                                                  : "[" + std::to_string(i) + "]") +
                            " = " + std::to_string(static_cast<long long>(v)) + " is outside [0, " +
                            std::to_string(bound) + ")");
    store(i, j, static_cast<Index>(v));
  });
}

}  // namespace

Eigen::MatrixXd real_matrix(py::handle array, const std::string& name, Eigen::Index rows, Eigen::Index cols) {
  return real_entries(checked(array, name, true, 2, rows, cols), name);
}

Vector node_vector(py::handle array, const std::string& name, Eigen::Index rows, Eigen::Index cols) {
  const py::array a = checked(array, name, true, 2, rows, cols);
  Vector out(a.shape(0) * a.shape(1));
  const py::ssize_t width = a.shape(1);
  real_entries(a, name, [&](py::ssize_t i, py::ssize_t j, double v) { out[i * width + j] = v; });
  return out;
}

Eigen::VectorXd real_vector(py::handle array, const std::string& name, Eigen::Index size) {
  return real_entries(checked(array, name, true, 1, size, 1), name).col(0);
}

Eigen::MatrixXi index_matrix(py::handle array, const std::string& name, Eigen::Index rows, Eigen::Index cols,
                             Index bound) {
  const py::array a = checked(array, name, false, 2, rows, cols);
  Eigen::MatrixXi out(a.shape(0), a.shape(1));
  index_entries(a, name, bound, [&](py::ssize_t i, py::ssize_t j, Index v) { out(i, j) = static_cast<int>(v); });
  return out;
}

std::vector<Index> index_vector(py::handle array, const std::string& name, Eigen::Index size, Index bound) {
  const py::array a = checked(array, name, false, 1, size, 1);
  std::vector<Index> out(static_cast<std::size_t>(a.shape(0)));
  index_entries(a, name, bound, [&](py::ssize_t i, py::ssize_t, Index v) { out[static_cast<std::size_t>(i)] = v; });
  return out;
}

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& v : j) out.append(to_python(v));
      return out;
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_python(v);
      return out;
    }
    default: throw std::invalid_argument("to_python: a JSON value of unsupported type");
  }
}

namespace {

/// The records' values under one key path, as one array (or a dict of arrays for objects).
py::object column(const nlohmann::json& records, const std::vector<std::string>& path) {
  auto at = [&](const nlohmann::json& r) -> const nlohmann::json& {
    const nlohmann::json* v = &r;
    for (const auto& k : path) v = &v->at(k);
    return *v;
  };
  const auto n = static_cast<py::ssize_t>(records.size());
  const nlohmann::json& first = at(records.front());
  if (first.is_object()) {
    py::dict out;
    for (const auto& [k, v] : first.items()) {
      std::vector<std::string> sub = path;
      sub.push_back(k);
      out[py::str(k)] = column(records, sub);
    }
    return out;
  }
  auto array_of = [&]<class T>(T) -> py::object {
    py::array_t<T> out(n);
    auto w = out.template mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = at(records[static_cast<std::size_t>(i)]).template get<T>();
    return out;
  };
  if (first.is_boolean()) return array_of(bool{});
  if (first.is_number_integer()) return array_of(std::int64_t{});
  if (first.is_number()) return array_of(double{});
  py::list out;
  for (const auto& r : records) out.append(to_python(at(r)));
  return out;
}

}  // namespace

py::dict summary_dict(const nlohmann::json& summary) {
  py::dict out;
  for (const auto& [k, v] : summary.items()) {
    if (k == "records" && v.is_array() && !v.empty() && v.front().is_object())
      out[py::str(k)] = column(v, {});
    else if (v.is_object() && v.contains("records"))
      out[py::str(k)] = summary_dict(v);
    else
      out[py::str(k)] = to_python(v);
  }
  return out;
}

Eigen::MatrixXd unflatten(const Vector& x, int d) {
  Eigen::MatrixXd out(x.size() / d, d);
  for (Eigen::Index v = 0; v < out.rows(); ++v) out.row(v) = x.segment(v * d, d).transpose();
  return out;
}

}  // namespace dd_opt::python
