// Engine::StepInTeam's meeting (dem/team_handshake.h): thread 0 gets the two largest displacements of
// the whole team, as one TwoLargest over every grain would, and each other thread gets thread 0's
// verdict of the same step, step after step, without a barrier between the steps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <thread>
#include <vector>

#include "dem/team_handshake.h"

namespace gouge::dem {
namespace {

TEST(TeamHandshake, GathersTheTeamsTwoLargestAsOneLoopOverAllGrainsWould) {
  // ties included: the second largest of {5, 5, 1} is 5, whichever thread holds which
  const std::vector<std::vector<double>> grains = {{5.0, 1.0}, {5.0}, {0.5, 4.0, 4.0}};
  TeamHandshake meet(3);
  TwoLargest all;
  for (int t = 0; t < 3; ++t) {
    TwoLargest mine;
    for (double d : grains[t]) {
      mine.Offer(d);
      all.Offer(d);
    }
    meet.Arrive(t, mine, 7);
  }
  const TwoLargest gathered = meet.Gather(3, 7);
  EXPECT_EQ(gathered.first, all.first);
  EXPECT_EQ(gathered.second, all.second);
  EXPECT_EQ(gathered.second, 5.0);
}

TEST(TeamHandshake, EachStepsVerdictReachesTheOtherThreadOfThatStep) {
  constexpr int kSteps = 20000;
  TeamHandshake meet(2);
  std::vector<int> seen(kSteps, -1);
  std::vector<double> gathered(kSteps, 0.0);
  auto verdict = [](std::int64_t tick) { return tick % 3 == 0; };
  auto moved = [](int t, std::int64_t tick) { return static_cast<double>((tick * 7 + t * 13) % 101); };
  int steps_of_other = 0;
  std::thread other([&] {  // as Engine::StepPlain's other threads: step after step while thread 0 says so
    for (std::int64_t tick = 1;; ++tick) {
      TwoLargest mine;
      mine.Offer(moved(1, tick));
      meet.Arrive(1, mine, tick);
      seen[tick - 1] = meet.AwaitRelease(tick) ? 1 : 0;
      ++steps_of_other;
      if (!meet.AwaitContinue(tick)) break;
    }
  });
  for (std::int64_t tick = 1; tick <= kSteps; ++tick) {
    TwoLargest mine;
    mine.Offer(moved(0, tick));
    meet.Arrive(0, mine, tick);
    gathered[tick - 1] = meet.Gather(2, tick).first;
    meet.Release(verdict(tick), tick);
    meet.Continue(tick < kSteps, tick);
  }
  other.join();
  EXPECT_EQ(steps_of_other, kSteps);
  for (std::int64_t tick = 1; tick <= kSteps; ++tick) {
    ASSERT_EQ(seen[tick - 1], verdict(tick) ? 1 : 0) << "step " << tick;
    ASSERT_EQ(gathered[tick - 1], std::max(moved(0, tick), moved(1, tick))) << "step " << tick;
  }
}

}  // namespace
}  // namespace gouge::dem
