// The STREAM-like bandwidth probe (memory_bandwidth.hpp). The kernels are Eigen expressions on
// mapped slices, so they run with the SIMD width the build compiles everything else for.
#include "memory_bandwidth.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <atomic>
#include <barrier>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

namespace dd_opt::bench {

namespace {

int arrays_of(BandwidthKernel k) { return k == BandwidthKernel::kRead ? 1 : k == BandwidthKernel::kCopy ? 2 : 3; }

/// One thread's slice: its arrays, touched first by that thread.
struct Slice {
  std::vector<Eigen::VectorXd> arrays;
  double sink = 0.0;  // keeps the read kernel's sum alive

  void sweep(BandwidthKernel k) {
    switch (k) {
      case BandwidthKernel::kRead: {
        // Eight running sums, added as packets: a single sum would wait on every add.
        using Block = Eigen::Array<double, 8, 1>;
        Block acc = Block::Zero();
        const double* a = arrays[0].data();
        for (Eigen::Index j = 0; j < arrays[0].size(); j += 8) acc += Eigen::Map<const Block>(a + j);
        sink += acc.sum();
        break;
      }
      case BandwidthKernel::kCopy: arrays[0] = arrays[1]; break;
      case BandwidthKernel::kTriad: arrays[0] = arrays[1] + 0.5 * arrays[2]; break;
    }
  }
};

}  // namespace

double measure_bandwidth(BandwidthKernel kernel, std::size_t bytes, const BandwidthProbeOptions& options) {
  if (bytes == 0) throw std::invalid_argument("measure_bandwidth: the working set must be > 0 bytes");
  if (options.threads < 1) throw std::invalid_argument("measure_bandwidth: threads must be >= 1");
  if (options.rounds < 1) throw std::invalid_argument("measure_bandwidth: rounds must be >= 1");
  if (!(options.min_round_s >= 0.0) || !std::isfinite(options.min_round_s))
    throw std::invalid_argument("measure_bandwidth: min_round_s must be finite and >= 0");
  const int T = options.threads;
  const int A = arrays_of(kernel);
  // Elements per array per thread: the working set split over threads and arrays.
  const Eigen::Index n = 8 * std::max<Eigen::Index>(2, static_cast<Eigen::Index>(bytes / (64u * A * T)));  // whole columns of 8
  const double bytes_per_sweep = 8.0 * A * static_cast<double>(n) * T;

  std::vector<Slice> slices(T);
  std::barrier sync(T);
  std::atomic<long long> sweeps{1};
  double best = 0.0;
  auto work = [&](int t) {
    Slice& s = slices[t];
    s.arrays.assign(A, Eigen::VectorXd());
    for (auto& a : s.arrays) a.setConstant(n, 1.0);  // first touch by this thread
    using clock = std::chrono::steady_clock;
    // Round 0 calibrates the number of sweeps per round (one sweep, after a warm-up sweep).
    for (int round = 0; round <= options.rounds; ++round) {
      s.sweep(kernel);
      sync.arrive_and_wait();
      const auto start = clock::now();
      const long long reps = round == 0 ? 1 : sweeps.load();
      for (long long r = 0; r < reps; ++r) s.sweep(kernel);
      sync.arrive_and_wait();
      if (t == 0) {
        const double seconds = std::chrono::duration<double>(clock::now() - start).count();
        if (round == 0)
          sweeps = std::max<long long>(1, static_cast<long long>(std::ceil(options.min_round_s / std::max(seconds, 1e-9))));
        else
          best = std::max(best, bytes_per_sweep * static_cast<double>(reps) / seconds / 1e9);
      }
      sync.arrive_and_wait();  // the calibrated count is visible to every thread
    }
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < T; ++t) helpers.emplace_back(work, t);
  work(0);
  for (auto& h : helpers) h.join();
  double sink = 0.0;
  for (const auto& s : slices) sink += s.sink;
  if (!std::isfinite(sink)) return 0.0;  // unreachable: the arrays hold ones
  return best;
}

}  // namespace dd_opt::bench
