// Thread count of the DEM engine (OpenMP). One process-wide setting, read by each Engine when it is
// built: the default is OMP_NUM_THREADS if it is set to a positive integer, else 1, so that runs, CI
// and tests are single-threaded unless asked otherwise. Whatever the count, a run gives the same
// trajectory bit for bit (force_kernel_impl.h: every grain sums its contacts in the one-thread order).
#pragma once

namespace gouge::dem {

/// OMP_NUM_THREADS if set to a positive integer, else 1.
int DefaultThreads();
/// Sets the thread count for engines built from now on (< 1: back to DefaultThreads()).
void SetThreads(int threads);
/// The thread count engines built now will use.
int Threads();

}  // namespace gouge::dem
