#include "core/progress_reporter.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <spdlog/sinks/sink.h>

#include "core/log.hpp"

namespace polargrain {
namespace {

std::string progress_duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long long s = std::llround(seconds);
  char buffer[32];
  if (s >= 3600) std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buffer, sizeof buffer, "%02lld:%02lld", s / 60, s % 60);
  return buffer;
}

// Whether stderr shows info lines: the logger passes them on and its first sink (stderr; a
// run.log capture comes after it) does not filter them.
bool progress_on_stderr() {
  const auto logger = spdlog::default_logger();
  if (!logger->should_log(spdlog::level::info)) return false;
  const auto& sinks = logger->sinks();
  return sinks.empty() || sinks.front()->level() <= spdlog::level::info;
}

}  // namespace

ProgressReporter::ProgressReporter(std::string label, long long total, std::string unit, std::FILE* stream,
                                   std::chrono::milliseconds plain_interval)
    : label_(std::move(label)), total_(total == unknown_total ? unknown_total : std::max(total, 0LL)), unit_(std::move(unit)), stream_(stream),
      plain_interval_(plain_interval), terminal_(isatty(fileno(stream)) != 0),
      clock_([] { return std::chrono::steady_clock::now(); }), start_(clock_()), last_report_(start_) {}

void ProgressReporter::set_clock(Clock clock) {
  clock_ = std::move(clock);
  start_ = last_report_ = clock_();
}

std::string ProgressReporter::line(long long done, double elapsed) const {
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const std::string detail = detail_.empty() ? "" : ", " + detail_;
  if (total_ == unknown_total) {
    char text[160];
    std::snprintf(text, sizeof text, "%lld %s, %.3g %s/s elapsed %s", done, unit_.c_str(), rate, unit_.c_str(),
                  progress_duration_text(elapsed).c_str());
    return label_ + ": " + text + detail;
  }
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : NAN;
  const double fraction = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  char tail[160];
  std::snprintf(tail, sizeof tail, "%lld/%lld %s (%.0f%%) %.3g %s/s elapsed %s ETA %s", done, total_, unit_.c_str(),
                100.0 * fraction, rate, unit_.c_str(), progress_duration_text(elapsed).c_str(),
                progress_duration_text(eta).c_str());
  if (!terminal_) return label_ + ": " + tail + detail;
  constexpr int width = 30;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  return label_ + " [" + std::string(static_cast<std::size_t>(filled), '#') +
         std::string(static_cast<std::size_t>(width - filled), '.') + "] " + tail + detail;
}

bool ProgressReporter::due() const {
  return clock_() - last_report_ >= (terminal_ ? std::chrono::milliseconds(200) : plain_interval_);
}

void ProgressReporter::update(long long done) {
  done_ = done;
  const auto now = clock_();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (terminal_) {
    if (now - last_report_ < std::chrono::milliseconds(200) || !progress_on_stderr()) return;
    std::fprintf(stream_, "\r%s", line(done, elapsed).c_str());
    std::fflush(stream_);
    bar_drawn_ = true;
  } else {
    if (now - last_report_ < plain_interval_) return;
    log::info("{}", line(done, elapsed));
  }
  ++reports_;
  last_report_ = now;
}

void ProgressReporter::finish() {
  const double elapsed = std::chrono::duration<double>(clock_() - start_).count();
  if (bar_drawn_) {
    std::fputs("\r\033[K", stream_);  // the bar gives way to the final line
    std::fflush(stream_);
  }
  const bool terminal = terminal_;
  terminal_ = false;  // the final line is a plain one, in the log
  log::info("{}", line(done_, elapsed));
  terminal_ = terminal;
}

}  // namespace polargrain
