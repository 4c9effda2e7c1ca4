// ScopedSingleThreadedBlas (include/dd_opt/linear/blas_threads.hpp): the run-time look-up of
// OpenBLAS's thread-count switch in the loaded process.
#include "dd_opt/linear/blas_threads.hpp"

#include <dlfcn.h>

namespace dd_opt {

ScopedSingleThreadedBlas::ScopedSingleThreadedBlas(bool active) {
  static const Api api = lookup();
  api_ = &api;
  if (active && api_->set && api_->get) {
    previous_ = api_->get();
    if (previous_ != 1) api_->set(1);
  }
}

ScopedSingleThreadedBlas::~ScopedSingleThreadedBlas() {
  if (api_->set && previous_ > 1) api_->set(previous_);
}

ScopedSingleThreadedBlas::Api ScopedSingleThreadedBlas::lookup() {
  Api api;
  api.set = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  api.get = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  return api;
}

}  // namespace dd_opt
