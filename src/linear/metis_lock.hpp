#pragma once
// Internal to the compiled library: the one lock of every METIS call (CHOLMOD's orderings in
// sparse_cholesky.cpp, the partitioners in decomposition/partitioner.cpp).
//
// METIS keeps its random-number state process-wide and reseeds it at the start of each call, so
// two calls that overlap in time draw from each other's sequence: their orderings and partitions,
// and with them roundoff and iteration counts, would depend on thread timing. Calls made one
// after the other each get their seed's sequence, whatever the order they take the lock in.

#include <mutex>

namespace dd_opt::detail {

std::mutex& metis_mutex();

}  // namespace dd_opt::detail
