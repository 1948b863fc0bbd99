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
  ProgressThrottle t(milliseconds(60), milliseconds(60));
  EXPECT_FALSE(t.due());
  EXPECT_FALSE(t.due(true));  // a short run says nothing at its end either
  std::this_thread::sleep_for(milliseconds(80));
  EXPECT_TRUE(t.due());
  EXPECT_TRUE(t.printed());
  EXPECT_FALSE(t.due());  // within the interval
  std::this_thread::sleep_for(milliseconds(80));
  EXPECT_TRUE(t.due());
  EXPECT_TRUE(t.due(true));  // it spoke, so it says that it finished
  EXPECT_GE(t.seconds(), 0.16);
}
