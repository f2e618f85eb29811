// Progress on stderr for the CLI's long phases: after a phase has run 2 s ($PBVR_PROGRESS_AFTER
// seconds, when set), one line, redrawn every half second, with the phase's name, its share done
// when known, and the time so far; the line of a phase that ran that long stays when it ends. Off
// with --quiet, when stderr is not a terminal, and on every rank but 0.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace pbvr::cli {

class Progress {
 public:
  explicit Progress(bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Whether progress is drawn: stderr is a terminal and not `quiet`.
  static bool wanted(bool quiet);

  void begin(std::string phase);
  // The share of the phase done, in [0, 1].
  void update(double fraction);
  void end();

 private:
  void draw(bool final);  // with mutex_ held
  void run();

  const bool enabled_;
  std::chrono::duration<double> quiet_for_;  // how long a phase runs before it is shown
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread ticker_;
  bool stop_ = false, active_ = false, shown_ = false;
  std::string phase_;
  double fraction_ = -1.0;  // < 0: unknown
  std::chrono::steady_clock::time_point started_;
};

}  // namespace pbvr::cli
