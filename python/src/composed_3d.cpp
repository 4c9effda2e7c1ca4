// The composed objective in 3D: one instantiation of the objective and of every registry method.
#include "composed_impl.hpp"

namespace dd_opt::python {
template std::unique_ptr<TypedObjective> build<3>(const Pieces&);
}  // namespace dd_opt::python
