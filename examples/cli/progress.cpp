#include "examples/cli/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
namespace pbvr::cli {

namespace {

constexpr auto kRedraw = std::chrono::milliseconds(500);

double quiet_seconds() {
  const char* after = std::getenv("PBVR_PROGRESS_AFTER");
  if (after == nullptr) return 2.0;
  char* end = nullptr;
  const double s = std::strtod(after, &end);
  return end != after && s >= 0.0 ? s : 2.0;
}

}  // namespace

Progress::Progress(bool enabled) : enabled_(enabled), quiet_for_(quiet_seconds()) {
  if (enabled_) ticker_ = std::thread([this] { run(); });
}

Progress::~Progress() {
  if (!enabled_) return;
  end();
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  ticker_.join();
}

bool Progress::wanted(bool quiet) { return !quiet && isatty(STDERR_FILENO) != 0; }

void Progress::begin(std::string phase) {
  if (!enabled_) return;
  end();
  const std::lock_guard lock(mutex_);
  phase_ = std::move(phase);
  fraction_ = -1.0;
  active_ = true;
  shown_ = false;
  started_ = std::chrono::steady_clock::now();
}

void Progress::update(double fraction) {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  fraction_ = fraction;
}

void Progress::end() {
  if (!enabled_) return;
  const std::lock_guard lock(mutex_);
  if (active_ && (shown_ || std::chrono::steady_clock::now() - started_ >= quiet_for_)) draw(true);
  active_ = false;
}

void Progress::draw(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  if (fraction_ >= 0.0) {
    std::fprintf(stderr, "\r\033[Kpbvr: %s %3.0f%% %.1f s%s", phase_.c_str(), 100.0 * fraction_, elapsed, final ? "\n" : "");
  } else {
    std::fprintf(stderr, "\r\033[Kpbvr: %s %.1f s%s", phase_.c_str(), elapsed, final ? "\n" : "");
  }
  std::fflush(stderr);
  shown_ = true;
}

void Progress::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, kRedraw);
    if (active_ && std::chrono::steady_clock::now() - started_ >= quiet_for_) draw(false);
  }
}

}  // namespace pbvr::cli
