// The method registries of the time-step objectives, compiled once (time_step_objective.hpp).
#include "dd_opt/elastodynamics/time_step_objective.hpp"

#define DD_OPT_INSTANTIATE_TIME_STEP_REGISTRY(MODEL, D) \
  template class dd_opt::MethodRegistry<dd_opt::elastodynamics::TimeStepObjective<MODEL, D>>;
DD_OPT_ELASTODYNAMICS_MODELS(DD_OPT_INSTANTIATE_TIME_STEP_REGISTRY)
#undef DD_OPT_INSTANTIATE_TIME_STEP_REGISTRY
