// The waits of a team of threads on one another without an OpenMP barrier: a thread publishes a value
// with the tick of the step it belongs to, another spins until that tick shows. One cache line crosses
// between the cores, where an OpenMP barrier of two threads costs about three round trips (1.45 us
// against a 150-480 ns round trip on the benchmark VM, bench/omp_barrier.cpp, bench/core_latency.cpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "dem/neighbor_list.h"

namespace gouge::dem {

/// Spins until ready(): a few thousand pauses, then yielding the core (on a loaded machine the thread
/// waited for may need it).
template <class Ready>
void SpinUntil(Ready ready) {
  for (int spin = 0; !ready(); ++spin) {
    if (spin < 2000) {
#if defined(__x86_64__) && defined(__GNUC__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

/// Engine::StepInTeam's meeting after the kick and drift: every thread hands in the two largest
/// displacements of its grains; thread 0 combines them, decides the rebuild and prepares the force
/// passes, then lets the others go. Padded: each thread writes its own line.
struct TeamHandshake {
  struct alignas(64) Arrival {
    TwoLargest moved;
    std::atomic<std::int64_t> tick{-1};
  };
  /// Thread 0's yes or no to the others for the step of `tick`: said once per step, heard by each of
  /// the others before thread 0 can say the next (it waits for their arrivals in between).
  struct alignas(64) Word {
    std::atomic<std::int64_t> tick{-1};
    bool yes = false;
    void Say(bool value, std::int64_t at) {
      yes = value;
      tick.store(at, std::memory_order_release);
    }
    bool Hear(std::int64_t at) const {
      SpinUntil([&] { return tick.load(std::memory_order_acquire) == at; });
      return yes;
    }
  };
  explicit TeamHandshake(int team)
      : size(team), arrivals(std::make_unique<Arrival[]>(static_cast<std::size_t>(team))) {}

  void Arrive(int t, const TwoLargest& moved, std::int64_t tick) {
    arrivals[t].moved = moved;
    arrivals[t].tick.store(tick, std::memory_order_release);
  }
  /// Thread 0: the two largest over the team's first `team` threads, once all have arrived.
  TwoLargest Gather(int team, std::int64_t tick) const {
    TwoLargest all;
    for (int u = 0; u < team; ++u) {
      SpinUntil([&] { return arrivals[u].tick.load(std::memory_order_acquire) == tick; });
      all.Offer(arrivals[u].moved.first);
      all.Offer(arrivals[u].moved.second);
    }
    return all;
  }
  void Release(bool rebuild, std::int64_t tick) { go.Say(rebuild, tick); }
  /// The others: thread 0's verdict, once it gave it.
  bool AwaitRelease(std::int64_t tick) const { return go.Hear(tick); }
  /// Engine::StepPlain: thread 0, once it has closed the step of `tick`, says whether another follows.
  void Continue(bool more, std::int64_t tick) { next.Say(more, tick); }
  /// The others, after their own kicks of the step of `tick`: thread 0's word.
  bool AwaitContinue(std::int64_t tick) const { return next.Hear(tick); }

  int size;
  std::unique_ptr<Arrival[]> arrivals;
  Word go;    ///< Release: rebuild the list
  Word next;  ///< Continue: another step follows
};

}  // namespace gouge::dem
