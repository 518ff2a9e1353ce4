#include "progress_display.hpp"

#include <chrono>
#include <cstdio>
#include <mutex>
#include <spdlog/details/null_mutex.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>
#include <string>

#include "crust/util/progress.hpp"

namespace crust::cli {
namespace {

std::mutex terminal_mutex;  // the log lines and the live line share stderr
bool live_line_shown = false;

class StderrSink : public spdlog::sinks::base_sink<spdlog::details::null_mutex> {
 public:
  explicit StderrSink(bool terminal) : terminal_(terminal) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    spdlog::memory_buf_t text;
    formatter_->format(msg, text);
    std::lock_guard lock(terminal_mutex);
    if (terminal_ && live_line_shown) std::fputs("\r\033[K", stderr), live_line_shown = false;
    std::fwrite(text.data(), 1, text.size(), stderr);
  }
  void flush_() override { std::fflush(stderr); }

 private:
  bool terminal_;
};

std::string human(double v) {
  char buf[32];
  if (v >= 1e6) std::snprintf(buf, sizeof buf, "%.1fM", v / 1e6);
  else if (v >= 1e3) std::snprintf(buf, sizeof buf, "%.1fk", v / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

std::string describe(const Progress::Snapshot& s) {
  char buf[160];
  if (s.total == 0 || s.done == 0) {
    std::snprintf(buf, sizeof buf, "[%s] %.0f s", s.stage.c_str(), s.seconds);
    return buf;
  }
  const double fraction = std::min(1.0, static_cast<double>(s.done) / static_cast<double>(s.total));
  const double rate = static_cast<double>(s.done) / std::max(s.seconds, 1e-9);
  const double eta = rate > 0 ? static_cast<double>(s.total - std::min(s.done, s.total)) / rate : 0;
  std::snprintf(buf, sizeof buf, "[%s] %3.0f%%  %s/s  ETA %.0f s", s.stage.c_str(), 100 * fraction,
                human(rate).c_str(), eta);
  return buf;
}

}  // namespace

std::shared_ptr<spdlog::sinks::sink> make_stderr_sink(bool terminal) { return std::make_shared<StderrSink>(terminal); }

ProgressDisplay::ProgressDisplay(const Progress& progress, bool terminal, bool enabled)
    : progress_(progress), terminal_(terminal) {
  if (enabled) thread_ = std::thread([this] { loop(); });
}

ProgressDisplay::~ProgressDisplay() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(terminal_mutex);
  if (live_line_shown) std::fputs("\r\033[K", stderr), live_line_shown = false;
}

void ProgressDisplay::loop() {
  using namespace std::chrono_literals;
  auto last_line = std::chrono::steady_clock::now();
  while (!stop_) {
    std::this_thread::sleep_for(terminal_ ? 200ms : 500ms);
    const Progress::Snapshot s = progress_.snapshot();
    if (s.stage.empty() || s.seconds < 1.0) continue;  // short stages need no display
    if (terminal_) {
      std::lock_guard lock(terminal_mutex);
      std::fprintf(stderr, "\r\033[K%s", describe(s).c_str());
      std::fflush(stderr);
      live_line_shown = true;
    } else if (std::chrono::steady_clock::now() - last_line > 5s) {
      last_line = std::chrono::steady_clock::now();
      spdlog::info("{}", describe(s));
    }
  }
}

}  // namespace crust::cli
