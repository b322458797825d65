// `rvs test` bookkeeping: one scenario run per case, what its summary.json says went wrong, the
// console table and the JUnit XML a CI page shows.
#pragma once

#include <string>
#include <vector>

namespace rvs::tools {

/// What one finished run says about itself (its summary.json and log).
struct TestOutcome {
  std::string result;    ///< PASS, FAIL, ERROR, STOP (interrupted), NONE (checks nothing)
  std::string headline;  ///< one line: the first failed expectation or the error, with its script line
  std::vector<std::string> failures;  ///< every failed expectation: text (value, limit) file:line
  std::string error;     ///< the scenario error, if the run stopped on one
};

struct TestCase {
  std::string file, name, out_dir, log;
  std::string folder;    ///< the scenario's folder (paper, faults, …): the JUnit classname
  bool skipped = false;  ///< a sweep scenario: judged by `rvs sweep`, not by one run
  /// The header's `-- @known-failing: why` (a bound rvs does not meet yet, measured): a failure is
  /// reported as XFAIL and does not fail the suite.
  std::string known_failing;
  int exit_code = -1;
  double seconds = 0.0;
  TestOutcome outcome;
};

/// Reads t.out_dir/summary.json and t.log after the run (t.exit_code set).
TestOutcome read_outcome(const TestCase& t);

/// The console table, one row per case, and the closing count line; returns (passed, failed, errors).
struct TestCounts {
  int passed = 0, failed = 0, errors = 0, skipped = 0, known_failing = 0;
};
TestCounts print_test_table(const std::vector<TestCase>& cases, double seconds);

/// JUnit XML: a testcase per scenario, classname its folder; a failure names each failed
/// expectation with value, limit and script line; an error the scenario error or the exit code.
void write_junit(const std::string& path, const std::vector<TestCase>& cases, double seconds);

std::string read_text(const std::string& path);

/// The reason on a scenario's `-- @known-failing:` header line, or empty.
std::string known_failing_reason(const std::string& file);

}  // namespace rvs::tools
