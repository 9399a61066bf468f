#include "dem/threads.h"

#include <cstdlib>
#include <string>

namespace gouge::dem {

namespace {
int g_threads = 0;  // 0: not set, use DefaultThreads()
}

int DefaultThreads() {
  const char* env = std::getenv("OMP_NUM_THREADS");
  if (env == nullptr) return 1;
  char* end = nullptr;
  const long n = std::strtol(env, &end, 10);  // "4" or "4,2" (nested lists: the first level counts)
  if (end == env || n < 1) return 1;
  return static_cast<int>(n > 1024 ? 1024 : n);
}

void SetThreads(int threads) { g_threads = threads < 1 ? 0 : threads; }

int Threads() { return g_threads > 0 ? g_threads : DefaultThreads(); }

}  // namespace gouge::dem
