// Progress scopes (a long loop's reports reach the innermost scope of its thread, and nobody else)
// and the throttle of progress lines (quiet at first, then at most one line per interval).
#include "isd/support/progress.h"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace isd::support;
using std::chrono::milliseconds;

TEST(ProgressScope, ReportsReachTheInnermostScopeOfTheThread) {
  std::vector<double> outer, inner;
  report_progress(1, 2);  // no scope: nothing happens
  {
    ProgressScope a([&](double f) { outer.push_back(f); });
    report_progress(1, 4);
    {
      ProgressScope b([&](double f) { inner.push_back(f); });
      report_progress(3, 4);
      report_progress(9, 4);  // past the end: 1, never more
    }
    report_progress(2, 4);
    report_progress(5, 0);                             // no total: no report
    std::thread other([] { report_progress(1, 2); });  // another thread has no scope
    other.join();
  }
  report_progress(1, 2);
  EXPECT_EQ(outer, (std::vector<double>{0.25, 0.5}));
  EXPECT_EQ(inner, (std::vector<double>{0.75, 1.0}));
}

TEST(ProgressScope, ASinkThatThrowsDoesNotStopTheWork) {
  ProgressScope s([](double) { throw std::runtime_error("stderr is closed"); });
  EXPECT_NO_THROW(report_progress(1, 2));
}

TEST(ProgressThrottle, QuietFirstThenAtMostOneLinePerInterval) {
  // Each check's margin is seconds, not milliseconds, so a loaded machine cannot flip it.
  ProgressThrottle quiet(milliseconds(10000), milliseconds(10000));
  EXPECT_FALSE(quiet.due());
  EXPECT_FALSE(quiet.due(true));  // a short run says nothing at its end either
  EXPECT_FALSE(quiet.printed());

  ProgressThrottle spoke(milliseconds(50), milliseconds(10000));
  std::this_thread::sleep_for(milliseconds(80));
  EXPECT_TRUE(spoke.due());
  EXPECT_TRUE(spoke.printed());
  EXPECT_FALSE(spoke.due());     // within the interval
  EXPECT_TRUE(spoke.due(true));  // it spoke, so it says that it finished
  EXPECT_GE(spoke.seconds(), 0.08);

  ProgressThrottle again(milliseconds(0), milliseconds(50));
  EXPECT_TRUE(again.due());
  std::this_thread::sleep_for(milliseconds(80));
  EXPECT_TRUE(again.due());  // the interval has passed
}
