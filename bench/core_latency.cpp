// Round trip of one cache line between two cores (thread A writes, thread B sees it and writes back),
// the cost behind every barrier and every grain whose data the other core wrote last. On a physical
// EPYC two cores of one CCX take about 50-100 ns; on a virtual machine it can be ten times that and
// change within minutes (the host places the two vCPUs), and the threaded step's speed-up with it.
// Build and run: g++ -O2 -pthread bench/core_latency.cpp -o /tmp/core_latency && /tmp/core_latency
// (bench/threads.sh does this itself and prints the figure next to its speed-up).
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

void Pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  pthread_setaffinity_np(pthread_self(), sizeof set, &set);  // best effort: unpinned works too
}

double RoundTripNs(int iterations) {
  alignas(64) static std::atomic<int> flag{0};
  flag.store(0);
  std::thread echo([&] {
    Pin(1);
    for (int k = 0; k < iterations; ++k) {
      while (flag.load(std::memory_order_acquire) != 1) {
      }
      flag.store(0, std::memory_order_release);
    }
  });
  Pin(0);
  const auto begin = std::chrono::steady_clock::now();
  for (int k = 0; k < iterations; ++k) {
    flag.store(1, std::memory_order_release);
    while (flag.load(std::memory_order_acquire) != 0) {
    }
  }
  const auto end = std::chrono::steady_clock::now();
  echo.join();
  return std::chrono::duration<double>(end - begin).count() / iterations * 1e9;
}

}  // namespace

int main() {
  std::vector<double> rounds;
  for (int r = 0; r < 5; ++r) rounds.push_back(RoundTripNs(100000));
  std::sort(rounds.begin(), rounds.end());
  std::printf("core-to-core round trip: median %.0f ns (min %.0f, max %.0f, 5 rounds of 100000)\n", rounds[2],
              rounds[0], rounds[4]);
}
