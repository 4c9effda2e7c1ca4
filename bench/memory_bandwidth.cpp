// The STREAM-like bandwidth probe (memory_bandwidth.hpp). The kernels are Eigen expressions on
// mapped slices, so they run with the SIMD width the build compiles everything else for.
#include "memory_bandwidth.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <atomic>
#include <barrier>
#include <chrono>
#include <cmath>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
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
  const Eigen::Index n = 8 * std::max<Eigen::Index>(2, static_cast<Eigen::Index>(bytes / (64u * A * T)));  // a multiple of the read kernel's 8
  const double bytes_per_sweep = 8.0 * A * static_cast<double>(n) * T;

  std::vector<Slice> slices(T);
  std::barrier sync(T);
  std::atomic<bool> out_of_memory{false};
  std::atomic<long long> sweeps{1};
  std::atomic<bool> calibrated{false};
  double best = 0.0;
  auto work = [&](int t) {
    Slice& s = slices[t];
    try {
      s.arrays.assign(A, Eigen::VectorXd());
      for (auto& a : s.arrays) a.setConstant(n, 1.0);  // first touch by this thread
    } catch (const std::bad_alloc&) {
      out_of_memory = true;
    }
    sync.arrive_and_wait();
    if (out_of_memory) return;  // every thread leaves here: none waits at a barrier alone
    using clock = std::chrono::steady_clock;
    // One timed round: every thread sweeps `sweeps` times between two barriers.
    auto round = [&] {
      s.sweep(kernel);  // warm-up: the slice in the cache that holds it
      sync.arrive_and_wait();
      const auto start = clock::now();
      const long long reps = sweeps.load();
      for (long long r = 0; r < reps; ++r) s.sweep(kernel);
      sync.arrive_and_wait();
      return std::pair{std::chrono::duration<double>(clock::now() - start).count(), reps};
    };
    // Calibration: double the sweeps until a round takes min_round_s (a sweep of a cache-sized
    // set is far shorter than the barriers around it).
    while (!calibrated) {
      const auto [seconds, reps] = round();
      if (t == 0) {
        if (seconds >= options.min_round_s || reps >= (1LL << 40))
          calibrated = true;
        else
          sweeps = 2 * reps;
      }
      sync.arrive_and_wait();  // the decision is visible to every thread
    }
    for (int r = 0; r < options.rounds; ++r) {
      const auto [seconds, reps] = round();
      if (t == 0) best = std::max(best, bytes_per_sweep * static_cast<double>(reps) / seconds / 1e9);
    }
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < T; ++t) helpers.emplace_back(work, t);
  work(0);
  for (auto& h : helpers) h.join();
  if (out_of_memory)
    throw std::runtime_error("measure_bandwidth: cannot allocate a working set of " + std::to_string(bytes) + " bytes");
  double sink = 0.0;
  for (const auto& s : slices) sink += s.sink;
  return std::isfinite(sink) ? best : 0.0;  // the sums are read, so the read kernel cannot be dropped
}

}  // namespace dd_opt::bench
