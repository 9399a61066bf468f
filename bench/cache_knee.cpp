// Where the machine's caches end, as the force pass sees them: the cost of independent loads at
// random places of one array, for arrays from 1 MB to 64 MB (and a streaming pass for comparison).
// The force pass reads every grain's data once per step and its partners' data from nearby, so its
// cost per particle-step steps up where the state of the layer (about 440 bytes per grain touched per
// step) outgrows a cache level: bench/scaling.sh's 2,500 grains sit in the L2 (1 MB), 10,000 in the
// L3, and 40,000 past the L3 the machine gives one process (the knee this program prints).
// Build and run: g++ -O2 bench/cache_knee.cpp -o /tmp/cache_knee && /tmp/cache_knee
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>

int main() {
  std::printf("%9s %22s %26s\n", "array MB", "stream (read+write)", "random independent load");
  for (double mb : {1.0, 2.0, 4.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0}) {
    const std::size_t n = static_cast<std::size_t>(mb * 1024 * 1024 / 8);
    std::vector<double> a(n, 1.0), b(n, 2.0);
    // stream: b = 1.0000001 a + b over the whole array, enough passes for about 1 GB of traffic
    const int passes = static_cast<int>(1024 / mb) + 2;
    const auto t0 = std::chrono::steady_clock::now();
    for (int p = 0; p < passes; ++p) {
      for (std::size_t i = 0; i < n; ++i) b[i] = a[i] * 1.0000001 + b[i];
    }
    const auto t1 = std::chrono::steady_clock::now();
    // random loads: n / 8 indices from a fixed linear congruential sequence, summed (the loads are
    // independent, as the partners of consecutive rows are)
    std::vector<std::uint32_t> idx(n / 8);
    std::uint64_t state = 12345;
    for (auto& k : idx) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      k = static_cast<std::uint32_t>((state >> 33) % n);
    }
    const int rounds = passes / 4 + 1;
    double sum = 0.0;
    const auto t2 = std::chrono::steady_clock::now();
    for (int p = 0; p < rounds; ++p) {
      for (std::uint32_t k : idx) sum += a[k];
    }
    const auto t3 = std::chrono::steady_clock::now();
    const double stream_s = std::chrono::duration<double>(t1 - t0).count();
    const double random_s = std::chrono::duration<double>(t3 - t2).count();
    std::printf("%9.0f %17.1f GB/s %21.2f ns each\n", mb, 3.0 * mb * passes / 1024.0 / stream_s,
                random_s / rounds / static_cast<double>(idx.size()) * 1e9);
    if (sum == 42.0 || b[n / 2] == 0.0) std::puts("");  // keep the loops
  }
  return 0;
}
