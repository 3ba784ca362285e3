#include "io/atomic_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <stdexcept>
#include <sys/file.h>
#include <unistd.h>

namespace dustagg {

namespace fs = std::filesystem;

StagedDirectory::StagedDirectory(fs::path target, bool overwrite)
    : target_(std::move(target)), overwrite_(overwrite) {
  if (fs::exists(target_) && !overwrite_)
    throw std::runtime_error(
        fmt::format("output directory '{}' exists; choose another or pass --overwrite", target_.string()));
  const fs::path parent = fs::absolute(target_).parent_path();
  staging_ = parent / fmt::format(".{}.partial-{}", target_.filename().string(), ::getpid());
  std::error_code err;
  fs::remove_all(staging_, err);
  if (!fs::create_directories(staging_, err) || err)
    throw std::runtime_error(fmt::format("cannot create output directory under '{}': {}", parent.string(),
                                         err ? err.message() : "unknown error"));
}

namespace {
fs::path resumable_staging(const fs::path& target) {
  return fs::absolute(target).parent_path() / fmt::format(".{}.partial", target.filename().string());
}

// An exclusive lock on STAGING/.lock, held while this process works in a resumable directory: a
// second process resuming (or overwriting) the same run is refused instead of racing the first.
int lock_staging(const fs::path& staging, const fs::path& target) {
  const int fd = ::open((staging / ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot lock '{}'", staging.string()));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw std::runtime_error(fmt::format("another dustagg process is working on '{}' ({} is locked)", target.string(), staging.string()));
  }
  return fd;
}
}  // namespace

StagedDirectory StagedDirectory::resumable(fs::path target, bool overwrite) {
  StagedDirectory d;
  d.target_ = std::move(target);
  d.overwrite_ = overwrite;
  d.keep_on_failure_ = true;
  if (fs::exists(d.target_) && !overwrite)
    throw std::runtime_error(fmt::format("output directory '{}' exists; choose another or pass --overwrite", d.target_.string()));
  d.staging_ = resumable_staging(d.target_);
  if (fs::exists(d.staging_)) {
    if (!overwrite)
      throw std::runtime_error(fmt::format("an interrupted run of '{}' exists ({}): continue it with --resume {}, or pass --overwrite",
                                           d.target_.string(), d.staging_.string(), d.target_.string()));
    ::close(lock_staging(d.staging_, d.target_));  // never remove what another process is writing
    fs::remove_all(d.staging_);
  }
  std::error_code err;
  if (!fs::create_directories(d.staging_, err) || err)
    throw std::runtime_error(fmt::format("cannot create output directory '{}': {}", d.staging_.string(), err ? err.message() : "unknown error"));
  d.lock_fd_ = lock_staging(d.staging_, d.target_);
  return d;
}

StagedDirectory StagedDirectory::resume(fs::path target) {
  StagedDirectory d;
  d.target_ = std::move(target);
  d.keep_on_failure_ = true;
  d.staging_ = resumable_staging(d.target_);
  if (!fs::is_directory(d.staging_))
    throw std::runtime_error(fmt::format("no interrupted run of '{}' to resume (no {})", d.target_.string(), d.staging_.string()));
  if (fs::exists(d.target_)) throw std::runtime_error(fmt::format("'{}' exists already: that run has finished", d.target_.string()));
  d.lock_fd_ = lock_staging(d.staging_, d.target_);
  return d;
}

StagedDirectory::StagedDirectory(StagedDirectory&& other) noexcept
    : target_(std::move(other.target_)), staging_(std::move(other.staging_)), overwrite_(other.overwrite_),
      committed_(other.committed_), keep_on_failure_(other.keep_on_failure_), lock_fd_(other.lock_fd_) {
  other.committed_ = true;  // the moved-from object owns nothing
  other.lock_fd_ = -1;
}

StagedDirectory::~StagedDirectory() {
  if (!committed_ && !keep_on_failure_) {
    std::error_code err;
    fs::remove_all(staging_, err);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void StagedDirectory::commit() {
  if (overwrite_ && fs::exists(target_)) fs::remove_all(target_);
  if (lock_fd_ >= 0) fs::remove(staging_ / ".lock");  // still held through the descriptor until closed
  fs::rename(staging_, target_);
  committed_ = true;
  if (lock_fd_ >= 0) ::close(lock_fd_), lock_fd_ = -1;
}

StagedFile::StagedFile(fs::path target, bool overwrite) : target_(std::move(target)) {
  if (fs::exists(target_) && !overwrite)
    throw std::runtime_error(fmt::format("output file '{}' exists; choose another or pass --overwrite", target_.string()));
  const fs::path parent = fs::absolute(target_).parent_path();
  if (!fs::is_directory(parent) || ::access(parent.c_str(), W_OK) != 0)
    throw std::runtime_error(fmt::format("cannot write '{}': directory '{}' is missing or not writable",
                                         target_.string(), parent.string()));
  staging_ = parent / fmt::format(".{}.partial-{}", target_.filename().string(), ::getpid());
  std::error_code err;
  fs::remove(staging_, err);
}

StagedFile::~StagedFile() {
  if (!committed_) {
    std::error_code err;
    fs::remove(staging_, err);
  }
}

void StagedFile::commit() {
  fs::rename(staging_, target_);  // atomic on one file system; replaces an existing target
  committed_ = true;
}

}  // namespace dustagg
