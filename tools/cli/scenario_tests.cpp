// `rvs test` bookkeeping (see scenario_tests.hpp).
#include "scenario_tests.hpp"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace rvs::tools {
namespace {

// Exit codes of `rvs run` (README.md).
constexpr int kExitOk = 0;
constexpr int kExitFailedExpectation = 1;
constexpr int kExitInterrupted = 130;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t') out += ' ';
        else out += c;
    }
  }
  return out;
}

std::string number(const nlohmann::json& v) {
  if (!v.is_number()) return "not measured";
  std::ostringstream s;
  s << v.get<double>();
  return s.str();
}

std::string result_of(int exit_code, bool checks_nothing) {
  if (checks_nothing && exit_code == kExitFailedExpectation) return "NONE";
  switch (exit_code) {
    case kExitOk: return "PASS";
    case kExitFailedExpectation: return "FAIL";
    case kExitInterrupted: return "STOP";
    default: return "ERROR";
  }
}

// The log's own error lines (`rvs: …`, `error …`) when there is no summary to read.
std::string log_error(const std::string& log_path) {
  std::istringstream log(read_text(log_path));
  std::string found;
  for (std::string line; std::getline(log, line);) {
    if (line.rfind("rvs", 0) == 0 || line.rfind("error", 0) == 0) found += (found.empty() ? "" : " | ") + line;
  }
  return found;
}

}  // namespace

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string known_failing_reason(const std::string& file) {
  std::istringstream text(read_text(file));
  const std::string mark = "-- @known-failing:";
  for (std::string line; std::getline(text, line);) {
    if (line.rfind(mark, 0) != 0) continue;
    const std::size_t start = line.find_first_not_of(' ', mark.size());
    return start == std::string::npos ? "(no reason given)" : line.substr(start);
  }
  return "";
}

TestOutcome read_outcome(const TestCase& t) {
  TestOutcome o;
  bool checks_nothing = false;
  const auto j = nlohmann::json::parse(read_text(t.out_dir + "/summary.json"), nullptr, false);
  if (j.is_object()) {
    checks_nothing = j.value("checks_nothing", false);
    if (j.contains("error") && j["error"].is_string()) o.error = j["error"].get<std::string>();
    for (const auto& e : j.value("expectations", nlohmann::json::array())) {
      if (e.value("passed", false)) continue;
      std::string line = e.value("text", std::string("?")) + " (value " + number(e["value"]) + ", limit " + number(e["limit"]) + ")";
      if (e.contains("where")) line += " " + e["where"].get<std::string>();
      o.failures.push_back(line);
    }
  }
  o.result = result_of(t.exit_code, checks_nothing);
  if (o.result == "FAIL" && !t.known_failing.empty()) o.result = "XFAIL";
  if (o.error.empty() && t.exit_code != kExitOk && t.exit_code != kExitFailedExpectation && t.exit_code != kExitInterrupted) {
    o.error = log_error(t.log);
    if (o.error.empty()) o.error = "exit code " + std::to_string(t.exit_code);
  }
  if (!o.error.empty()) o.headline = o.error;
  else if (checks_nothing) o.headline = "checks nothing: the script has no expect{}";
  else if (!o.failures.empty()) o.headline = o.failures.front() + (o.failures.size() > 1 ? " (+" + std::to_string(o.failures.size() - 1) + " more)" : "");
  return o;
}

TestCounts print_test_table(const std::vector<TestCase>& cases, double seconds) {
  TestCounts n;
  std::printf("%-28s %-6s %5s %8s  %s\n", "scenario", "result", "exit", "time", "what failed (log)");
  for (const auto& t : cases) {
    if (t.skipped) {
      std::printf("%-28s %-6s %5s %8s  a sweep (kind = \"sweep\"): rvs sweep %s --runs N\n", t.name.c_str(), "SKIP", "-", "-",
                  t.file.c_str());
      ++n.skipped;
      continue;
    }
    std::string detail = t.outcome.headline.empty() ? t.log : t.outcome.headline + "  (" + t.log + ")";
    if (t.outcome.result == "XFAIL") detail = "known failing: " + t.known_failing + "; " + detail;
    std::printf("%-28s %-6s %5d %7.1fs  %s\n", t.name.c_str(), t.outcome.result.c_str(), t.exit_code, t.seconds, detail.c_str());
    n.passed += t.exit_code == kExitOk;
    n.known_failing += t.outcome.result == "XFAIL";
    n.failed += t.exit_code == kExitFailedExpectation && t.outcome.result != "XFAIL";
    n.errors += t.exit_code != kExitOk && t.exit_code != kExitFailedExpectation;
  }
  std::printf("%d passed, %d failed, %d errors, %d skipped of %zu in %.1f s\n", n.passed, n.failed, n.errors, n.skipped, cases.size(),
              seconds);
  if (n.known_failing) std::printf("%d known failing (XFAIL: a header's @known-failing bound, failing as measured)\n", n.known_failing);
  return n;
}

void write_junit(const std::string& path, const std::vector<TestCase>& cases, double seconds) {
  int failures = 0, errors = 0, skipped = 0;
  for (const auto& t : cases) {
    skipped += t.skipped || t.outcome.result == "XFAIL";
    if (t.skipped || t.outcome.result == "XFAIL") continue;
    failures += t.exit_code == kExitFailedExpectation;
    errors += t.exit_code != kExitOk && t.exit_code != kExitFailedExpectation;
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  const std::string counts = "tests=\"" + std::to_string(cases.size()) + "\" failures=\"" + std::to_string(failures) +
                             "\" errors=\"" + std::to_string(errors) + "\" skipped=\"" + std::to_string(skipped) + "\" time=\"" +
                             std::to_string(seconds) + "\"";
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites " << counts << ">\n  <testsuite name=\"rvs scenarios\" "
      << counts << ">\n";
  for (const auto& t : cases) {
    out << "    <testcase classname=\"" << xml_escape(t.folder.empty() ? "scenarios" : t.folder) << "\" name=\""
        << xml_escape(t.name) << "\" file=\"" << xml_escape(t.file) << "\" time=\"" << t.seconds << "\"";
    if (t.outcome.result == "XFAIL") {
      out << ">\n      <skipped message=\"known failing: " << xml_escape(t.known_failing + "; " + t.outcome.headline) << "\"/>\n    </testcase>\n";
      continue;
    }
    if (t.skipped) {
      out << ">\n      <skipped message=\"a sweep scenario (kind = &quot;sweep&quot;): run it with rvs sweep\"/>\n    </testcase>\n";
      continue;
    }
    if (t.exit_code == kExitOk) {
      out << "/>\n";
      continue;
    }
    const TestOutcome& o = t.outcome;
    const bool failed = t.exit_code == kExitFailedExpectation;
    const char* tag = failed ? "failure" : "error";
    std::string body;
    for (const auto& f : o.failures) body += f + "\n";
    if (!o.error.empty()) body += o.error + "\n";
    out << ">\n      <" << tag << " message=\"" << xml_escape(o.headline.empty() ? "exit code " + std::to_string(t.exit_code) : o.headline)
        << "\" type=\"" << o.result << "\">" << xml_escape(body) << "</" << tag << ">\n";
    out << "      <system-out>" << xml_escape(read_text(t.log)) << "</system-out>\n    </testcase>\n";
  }
  out << "  </testsuite>\n</testsuites>\n";
}

}  // namespace rvs::tools
