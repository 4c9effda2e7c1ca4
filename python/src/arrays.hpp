#pragma once
/// @file
/// NumPy arrays in and out of the module: checked conversions (dtype, shape, contiguity,
/// finiteness, index range, each error naming the argument) and JSON values as Python objects.

#include "dd_opt/core/types.hpp"

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace dd_opt::python {

namespace py = pybind11;

/// A float64 array of shape (rows, cols) with finite entries, copied once into an Eigen matrix.
/// `cols` < 0 accepts any column count, `rows` < 0 any row count. C- or Fortran-contiguous.
/// @throws py::type_error (not an array, another dtype), py::value_error (shape, contiguity,
///         a NaN or infinite entry), each naming `name`.
Eigen::MatrixXd real_matrix(py::handle array, const std::string& name, Eigen::Index rows, Eigen::Index cols);
/// The same array of shape (rows, cols) copied once into a node-major vector (entry (i, j) at
/// i·cols + j): positions as the solvers hold them.
Vector node_vector(py::handle array, const std::string& name, Eigen::Index rows, Eigen::Index cols);
/// A float64 array of shape (size,) (`size` < 0: any) with finite entries.
Eigen::VectorXd real_vector(py::handle array, const std::string& name, Eigen::Index size);
/// An integer array of shape (rows, cols) (`rows` < 0: any) whose entries lie in [0, bound).
Eigen::MatrixXi index_matrix(py::handle array, const std::string& name, Eigen::Index rows, Eigen::Index cols,
                             Index bound);
/// An integer array of shape (size,) (`size` < 0: any) whose entries lie in [0, bound).
std::vector<Index> index_vector(py::handle array, const std::string& name, Eigen::Index size, Index bound);

/// A JSON value as Python objects (dict, list, str, int, float, bool, None).
py::object to_python(const nlohmann::json& value);
/// A summary object as a dict; its "records" (a list of objects with the same keys) become
/// one NumPy array per key (nested objects: a dict of arrays).
py::dict summary_dict(const nlohmann::json& summary);

/// The n × d matrix of a node-major vector.
Eigen::MatrixXd unflatten(const Vector& x, int d);

}  // namespace dd_opt::python
