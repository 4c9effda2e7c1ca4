// The composed objective in 2D: one instantiation of the objective and of every registry method.
#include "composed_impl.hpp"

namespace dd_opt::python {
template std::unique_ptr<TypedObjective> build<2>(const Pieces&);
}  // namespace dd_opt::python
