// Steering: the transfer function file a user edits while the solver runs, and the thread that
// looks at it between steps.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/color/transfer_function.h"
#include "core/status.h"

namespace pbvr::insitu {

// A TF spec ("FILE.json", "FILE.json#Preset" or a built-in name) and, for a file, what was last
// seen of it. A change is noticed by the file's identity (inode, size, modification time), so
// a file replaced by rename (write, then rename: the atomic way) is always seen; its text is read
// and parsed, and only a text that differs from the current one is a new TF.
class TfSource {
 public:
  // Loads the spec; invalid_argument naming the file and the problem when it does not parse.
  static core::Result<TfSource> open(const std::string& spec);

  // Another rank's copy of rank 0's source, under a communicator: the TF rank 0 read from the
  // spec's file (`file_text`), or the built-in preset (nothing); it never reads the file itself,
  // and changes come from rank 0 (adopt).
  static core::Result<TfSource> replica(const std::string& spec, const std::optional<std::string>& file_text);
  // Rank 0's new text (it parsed there): parsed and made current, as poll would.
  core::Status adopt(std::string text);

  bool is_file() const { return !path_.empty(); }
  const std::string& text() const { return text_; }
  bool builtin() const { return path_.empty(); }
  const core::TransferFunction& current() const { return current_; }
  // 0 for the TF opened, +1 for each change applied.
  int revision() const { return revision_; }

  // A new TF when the file changed and parses (it becomes current); nothing when it did not
  // change; the parse or read error of a torn or invalid file (current kept), reported once per
  // version of the file.
  core::Result<std::optional<core::TransferFunction>> poll();

 private:
  struct Identity {
    std::uintmax_t inode = 0, size = 0;
    std::int64_t mtime_ns = 0;
    bool operator==(const Identity&) const = default;
  };
  static std::optional<Identity> identity(const std::filesystem::path& path);

  std::filesystem::path path_;  // empty: a built-in preset
  std::string preset_;          // after '#'
  std::string text_;            // of current_
  std::optional<Identity> seen_;
  core::TransferFunction current_;
  int revision_ = 0;
};

// A thread that runs `check` every `interval` and when poked, until destroyed. Checks never
// overlap; `check` does its own locking.
class Watcher {
 public:
  Watcher(std::chrono::duration<double> interval, std::function<void()> check);
  ~Watcher();
  Watcher(const Watcher&) = delete;
  Watcher& operator=(const Watcher&) = delete;

  // Runs one check now (without waiting for the interval) and waits until it is done; false when
  // it did not finish within `timeout`. The deterministic hook the tests drive the thread with.
  bool check_now(std::chrono::milliseconds timeout);

 private:
  void run();

  std::chrono::duration<double> interval_;
  std::function<void()> check_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::uint64_t requested_ = 0, completed_ = 0;
  bool stop_ = false;
  std::thread thread_;  // last: started once the members above exist
};

}  // namespace pbvr::insitu
