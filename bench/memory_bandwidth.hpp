#pragma once
/// @file
/// A STREAM-like probe of the memory bandwidth `threads` threads reach on this machine, over a
/// working set of a given size: small sets measure the caches that hold them, large ones main
/// memory. Each thread streams its own contiguous slice, which it allocated and first touched
/// (so on a NUMA machine it sits near the thread); a round repeats the sweep until it took a
/// minimum time, and the best of several rounds is reported (STREAM's convention). GB = 10⁹ B.

#include <cstddef>

namespace dd_opt::bench {

enum class BandwidthKernel {
  kRead,   ///< s += a[i]: 8 bytes per element
  kCopy,   ///< a[i] = b[i]: 16 bytes per element (the write-allocate read not counted)
  kTriad,  ///< a[i] = b[i] + q c[i]: 24 bytes per element (likewise)
};

struct BandwidthProbeOptions {
  int threads = 1;
  int rounds = 5;              ///< the best of this many rounds
  double min_round_s = 0.05;   ///< each round repeats the sweep until it took this long
};

/// GB/s of `kernel` over a working set of `bytes` bytes (all of its arrays together) on
/// `options.threads` threads. The sweeps per round are doubled from one until a round takes
/// `options.min_round_s`, then `options.rounds` rounds are timed.
/// @throws std::invalid_argument unless bytes > 0, threads ≥ 1, rounds ≥ 1 and min_round_s is
/// finite and ≥ 0; std::runtime_error when the working set cannot be allocated.
double measure_bandwidth(BandwidthKernel kernel, std::size_t bytes, const BandwidthProbeOptions& options);

}  // namespace dd_opt::bench
