// dem::StopSignalScope (dem/stop_signal.h): inside a scope SIGTERM/SIGINT are recorded instead of
// ending the process; a nested scope (a run inside a study) keeps what the outer one recorded, and
// only the outermost scope's end gives the old handlers back.
#include <gtest/gtest.h>

#include <csignal>

#include "dem/stop_signal.h"

namespace gouge::dem {
namespace {

// The handler now installed for sig.
void (*Handler(int sig))(int) {
  struct sigaction now {};
  sigaction(sig, nullptr, &now);
  return now.sa_handler;
}

TEST(StopSignal, IsRecordedInsideAScopeAndKeptByANestedOne) {
  ASSERT_EQ(Handler(SIGTERM), SIG_DFL);
  {
    StopSignalScope study(true);
    EXPECT_EQ(StopSignal(), 0);
    ASSERT_EQ(std::raise(SIGTERM), 0);  // would end the test process without the scope
    EXPECT_EQ(StopSignal(), SIGTERM);
    {
      StopSignalScope run(true);  // a run started after the study was told to stop sees it at once
      EXPECT_EQ(StopSignal(), SIGTERM);
    }
    EXPECT_NE(Handler(SIGTERM), SIG_DFL) << "the inner scope's end gave the default handler back too early";
    StopSignalScope inert(false);
    EXPECT_EQ(StopSignal(), SIGTERM);
  }
  EXPECT_EQ(Handler(SIGTERM), SIG_DFL);
  EXPECT_EQ(Handler(SIGINT), SIG_DFL);
  StopSignalScope again(true);  // a new outermost scope starts with nothing recorded
  EXPECT_EQ(StopSignal(), 0);
  ASSERT_EQ(std::raise(SIGINT), 0);
  EXPECT_EQ(StopSignal(), SIGINT);
}

TEST(StopSignal, AnInertScopeInstallsNothing) {
  StopSignalScope off(false);
  EXPECT_EQ(Handler(SIGTERM), SIG_DFL);
  EXPECT_EQ(Handler(SIGINT), SIG_DFL);
}

}  // namespace
}  // namespace gouge::dem
