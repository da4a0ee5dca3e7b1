#pragma once
// Progress of long stages (campaign jobs, RVE sizes, packings, a DNS's solve): on a terminal a
// bar on stderr redrawn in place with rate and ETA; otherwise (CI, pipes, log files) an info
// line of the log (stderr and run.log) at most every `plain_interval`, and one at the end.
// Nothing reaches stderr when the log level is above info (--log-level warn).
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

namespace polargrain {

class ProgressReporter {
 public:
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  /// The interval between two plain lines unless the caller chooses another.
  static constexpr std::chrono::milliseconds default_interval{2000};
  /// A total not known in advance (a packing's steps): lines show the count and rate only.
  static constexpr long long unknown_total = -1;

  /// `total` work units named `unit` ("jobs", "steps"), or unknown_total; a terminal bar goes
  /// to `stream` (stderr).
  ProgressReporter(std::string label, long long total, std::string unit = "items", std::FILE* stream = stderr,
                   std::chrono::milliseconds plain_interval = default_interval);
  /// Force the terminal or plain mode (tests); by default detected with isatty.
  void set_terminal(bool terminal) { terminal_ = terminal; }
  /// The clock the intervals and rates are measured with (tests inject one); restarts the count.
  void set_clock(Clock clock);

  /// Extra counters shown after the rate and ETA (e.g. "12 reused, 1 failed"); "" for none.
  void set_detail(std::string detail) { detail_ = std::move(detail); }

  /// Records that `done` units are complete (absolute count) and reports when due.
  void update(long long done);
  /// Whether update() would report now (to build a costly detail only then).
  bool due() const;
  /// Final report (always logged at info level).
  void finish();

  /// The report line for `done` units after `elapsed` seconds (exposed for tests).
  std::string line(long long done, double elapsed_seconds) const;
  /// How many lines (or bar redraws) update() has written so far, the final one not counted.
  int reports() const { return reports_; }

 private:
  std::string label_;
  long long total_;
  std::string unit_;
  std::FILE* stream_;
  std::chrono::milliseconds plain_interval_;
  bool terminal_;
  Clock clock_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_report_;
  long long done_ = 0;
  int reports_ = 0;
  bool bar_drawn_ = false;
  std::string detail_;
};

}  // namespace polargrain
