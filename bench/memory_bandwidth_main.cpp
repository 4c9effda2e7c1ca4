// dd_opt_memory_bandwidth [THREADS]: read, copy and triad GB/s of THREADS threads (default 1)
// over working sets from 32 KiB to 1 GiB (memory_bandwidth.hpp), one line per size.
#include "memory_bandwidth.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  using namespace dd_opt::bench;
  BandwidthProbeOptions options;
  if (argc > 2 || (argc == 2 && (options.threads = std::atoi(argv[1])) < 1)) {
    std::fprintf(stderr, "usage: %s [THREADS]   (THREADS: a positive integer, got \"%s\")\n", argv[0],
                 argc == 2 ? argv[1] : "");
    return 2;
  }
  try {
    std::printf("%12s %10s %10s %10s   (GB/s, %d thread%s, best of %d rounds)\n", "working set", "read", "copy",
                "triad", options.threads, options.threads == 1 ? "" : "s", options.rounds);
    for (std::size_t kib = 32; kib <= (std::size_t{1} << 20); kib *= 4) {
      const std::size_t bytes = kib << 10;
      const std::string size = kib < 1024 ? std::to_string(kib) + " KiB" : std::to_string(kib >> 10) + " MiB";
      std::printf("%12s %10.1f %10.1f %10.1f\n", size.c_str(), measure_bandwidth(BandwidthKernel::kRead, bytes, options),
                  measure_bandwidth(BandwidthKernel::kCopy, bytes, options),
                  measure_bandwidth(BandwidthKernel::kTriad, bytes, options));
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dd_opt_memory_bandwidth: %s\n", e.what());
    return 1;
  }
  return 0;
}
