#pragma once
/// @file
/// Keeps a multithreaded BLAS out of the way while many factorizations run in parallel.
///
/// CHOLMOD's supernodal factorization calls BLAS. When DOT factors or back-solves its
/// subdomains concurrently on TBB's threads, a BLAS that also spawns its own threads (OpenBLAS's
/// pthreads build, Debian's default) oversubscribes the cores and serializes on its internal
/// locks; measured on bunny5K with 6 subdomains on 2 cores, the factorizations took 3–5× longer.
/// `ScopedSingleThreadedBlas` sets the BLAS to one thread for its lifetime when the loaded BLAS
/// offers a run-time switch (OpenBLAS: `openblas_set_num_threads`), and does nothing otherwise.

/// Part of `dd_opt::linear`: the look-up (dlsym, once per process) is compiled there, so this
/// header does not include <dlfcn.h>.

namespace dd_opt {

class ScopedSingleThreadedBlas {
 public:
  /// @param active false: leave the BLAS as it is (e.g. when only one factorization runs).
  explicit ScopedSingleThreadedBlas(bool active = true);
  ~ScopedSingleThreadedBlas();
  ScopedSingleThreadedBlas(const ScopedSingleThreadedBlas&) = delete;
  ScopedSingleThreadedBlas& operator=(const ScopedSingleThreadedBlas&) = delete;

 private:
  struct Api {  // the loaded BLAS's thread-count switch; null where it has none
    void (*set)(int) = nullptr;
    int (*get)() = nullptr;
  };
  static Api lookup();
  const Api* api_ = nullptr;
  int previous_ = 1;
};

}  // namespace dd_opt
