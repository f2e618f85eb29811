#include "insitu/steering.h"

#include <sys/stat.h>

#include "core/io/parse.h"

namespace pbvr::insitu {

namespace {

using core::cat;
using core::Code;
using core::error;

core::Result<std::string> read_text(const std::filesystem::path& path) {
  return core::io::read_file(path, core::kMaxTransferFunctionFileBytes);
}

}  // namespace

std::optional<TfSource::Identity> TfSource::identity(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return Identity{static_cast<std::uintmax_t>(st.st_ino), static_cast<std::uintmax_t>(st.st_size),
                  static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

core::Result<TfSource> TfSource::open(const std::string& spec) {
  TfSource source;
  std::vector<std::string> notes;
  PBVR_ASSIGN_OR_RETURN(source.current_, core::load_transfer_function(spec, &notes));
  const std::string file = spec.substr(0, spec.find('#'));
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) {
    source.path_ = file;
    if (file.size() < spec.size()) source.preset_ = spec.substr(file.size() + 1);
    source.seen_ = identity(source.path_);
    PBVR_ASSIGN_OR_RETURN(source.text_, read_text(source.path_));
  }
  return source;
}

core::Result<TfSource> TfSource::replica(const std::string& spec, const std::optional<std::string>& file_text) {
  if (!file_text) return open(spec);  // a built-in preset: no file
  TfSource source;
  source.path_ = spec.substr(0, spec.find('#'));
  if (source.path_.string().size() < spec.size()) source.preset_ = spec.substr(source.path_.string().size() + 1);
  PBVR_TRY(source.adopt(*file_text));
  source.revision_ = 0;
  return source;
}

core::Status TfSource::adopt(std::string text) {
  PBVR_ASSIGN_OR_RETURN(current_, core::parse_transfer_function(text, path_.string(), preset_));
  text_ = std::move(text);
  ++revision_;
  return core::Status::success();
}

core::Result<std::optional<core::TransferFunction>> TfSource::poll() {
  if (path_.empty()) return std::optional<core::TransferFunction>{};
  const std::optional<Identity> now = identity(path_);
  // A missing file is a rename in progress or a user's mistake; either way the TF stays.
  if (!now || now == seen_) return std::optional<core::TransferFunction>{};
  seen_ = now;
  PBVR_ASSIGN_OR_RETURN(std::string text, read_text(path_));
  if (text == text_) return std::optional<core::TransferFunction>{};
  auto parsed = core::parse_transfer_function(text, path_.string(), preset_);
  if (!parsed.ok()) {
    return error(parsed.status().code, cat("transfer function not changed (the previous one stays): ", parsed.status().message));
  }
  text_ = std::move(text);
  current_ = std::move(parsed).value();
  ++revision_;
  return std::optional<core::TransferFunction>{current_};
}

Watcher::Watcher(std::chrono::duration<double> interval, std::function<void()> check)
    : interval_(interval), check_(std::move(check)), thread_([this] { run(); }) {}

Watcher::~Watcher() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool Watcher::check_now(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  const std::uint64_t ticket = ++requested_;
  wake_.notify_all();
  return done_.wait_for(lock, timeout, [&] { return completed_ >= ticket; });
}

void Watcher::run() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    const std::uint64_t before = requested_;
    wake_.wait_for(lock, interval_, [&] { return stop_ || requested_ != before || requested_ != completed_; });
    if (stop_) break;
    const std::uint64_t serving = requested_;
    lock.unlock();
    check_();
    lock.lock();
    completed_ = serving;
    done_.notify_all();
  }
}

}  // namespace pbvr::insitu
