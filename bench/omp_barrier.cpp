// Cost of an OpenMP fork/join and of a barrier on the machine, 2 threads (bench/README.md, threads).
// Build and run: g++ -O2 -fopenmp bench/omp_barrier.cpp -o /tmp/omp_barrier &&
//   OMP_WAIT_POLICY=PASSIVE /tmp/omp_barrier && OMP_WAIT_POLICY=ACTIVE /tmp/omp_barrier
#include <omp.h>

#include <chrono>
#include <cstdio>

int main() {
  constexpr int kRepeats = 20000;
  double work[2] = {0.0, 0.0};  // something for each thread to touch
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < kRepeats; ++r) {
#pragma omp parallel num_threads(2)
    work[omp_get_thread_num()] += 1.0;
  }
  const auto t1 = std::chrono::steady_clock::now();
#pragma omp parallel num_threads(2)
  for (int r = 0; r < kRepeats; ++r) {
#pragma omp barrier
    work[omp_get_thread_num()] += 1.0;
  }
  const auto t2 = std::chrono::steady_clock::now();
  const auto us = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count() / kRepeats * 1e6; };
  std::printf("fork/join %.2f us, barrier %.2f us (2 threads; checksum %.0f)\n", us(t0, t1), us(t1, t2),
              work[0] + work[1]);
}
