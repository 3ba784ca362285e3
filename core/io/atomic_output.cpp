#include "io/atomic_output.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <sys/file.h>
#include <unistd.h>

#include "version.hpp"

namespace dustagg {

namespace fs = std::filesystem;

namespace {

// Whether `inner` is `outer` or lies inside it (both as the file system resolves them).
bool lies_within(const fs::path& inner, const fs::path& outer) {
  const fs::path a = fs::weakly_canonical(fs::absolute(inner)), b = fs::weakly_canonical(fs::absolute(outer));
  auto i = a.begin();
  for (auto j = b.begin(); j != b.end(); ++j, ++i)
    if (i == a.end() || *i != *j) return false;
  return true;
}

// The checks of an output target before any work: an existing one is replaced only with --overwrite and
// only when replacing it loses nothing of the user's.
void check_target(const fs::path& target, bool overwrite, const std::vector<fs::path>& inputs) {
  if (!fs::exists(target)) return;
  const std::string name = target.string();
  if (!overwrite) throw std::runtime_error(fmt::format("output directory '{}' exists; choose another or pass --overwrite", name));
  if (!fs::is_directory(target))
    throw std::runtime_error(fmt::format("--overwrite: '{}' is a file, not an output directory of dustagg; refusing to replace it", name));
  if (lies_within(fs::current_path(), target))
    throw std::runtime_error(fmt::format("--overwrite: '{}' is the current directory or holds it; refusing to replace it", name));
  for (const fs::path& input : inputs)
    if (!input.empty() && lies_within(input, target))
      throw std::runtime_error(fmt::format("--overwrite: '{}' holds '{}', an input of this run; refusing to replace it", name, input.string()));
  if (!fs::is_regular_file(target / output_marker))
    throw std::runtime_error(fmt::format("--overwrite: '{}' was not written by dustagg (it has no {}); refusing to remove it: "
                                         "choose another output or remove it yourself", name, output_marker));
}

void write_marker(const fs::path& staging) {
  std::ofstream(staging / output_marker) << nlohmann::json{{"written_by", "dustagg"}, {"version", version_string}}.dump() << "\n";
}

}  // namespace

StagedDirectory::StagedDirectory(fs::path target, bool overwrite, const std::vector<fs::path>& inputs)
    : target_(std::move(target)), overwrite_(overwrite) {
  check_target(target_, overwrite_, inputs);
  const fs::path parent = fs::absolute(target_).parent_path();
  staging_ = parent / fmt::format(".{}.partial-{}", target_.filename().string(), ::getpid());
  std::error_code err;
  fs::remove_all(staging_, err);
  if (!fs::create_directories(staging_, err) || err)
    throw std::runtime_error(fmt::format("cannot create output directory under '{}': {}", parent.string(),
                                         err ? err.message() : "unknown error"));
  write_marker(staging_);
}

fs::path resumable_staging(const fs::path& target) {
  return fs::absolute(target).parent_path() / fmt::format(".{}.partial", target.filename().string());
}

namespace {

// A lock on STAGING/.lock, held while this process works in a resumable directory: exclusive for a
// process that works on it alone (a second process resuming or overwriting the same run is refused
// instead of racing the first), shared for the workers of a sweep, which coordinate launch by launch.
int lock_staging(const fs::path& staging, const fs::path& target, int mode = LOCK_EX) {
  const int fd = ::open((staging / ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot lock '{}'", staging.string()));
  if (::flock(fd, mode | LOCK_NB) != 0) {
    ::close(fd);
    throw std::runtime_error(fmt::format("another dustagg process is working on '{}' ({} is locked)", target.string(), staging.string()));
  }
  return fd;
}
}  // namespace

namespace {
// Present in a resumable staging directory once it holds something to resume from.
constexpr const char* resumable_marker = ".resumable";
}  // namespace

// The static constructors fill in the object's staging path only once the directory is theirs: an
// object that throws before then must not remove what its destructor would otherwise clean up.
StagedDirectory StagedDirectory::resumable(fs::path target, bool overwrite, const std::vector<fs::path>& inputs) {
  check_target(target, overwrite, inputs);
  const fs::path staging = resumable_staging(target);
  if (fs::exists(staging)) {
    if (!overwrite && fs::exists(staging / resumable_marker))
      throw std::runtime_error(fmt::format("an interrupted run of '{}' exists ({}): continue it with --resume {}, or pass --overwrite",
                                           target.string(), staging.string(), target.string()));
    ::close(lock_staging(staging, target));  // never remove what another process is writing
    fs::remove_all(staging);  // nothing to resume from (a run killed before its first checkpoint), or --overwrite
  }
  std::error_code err;
  if (!fs::create_directories(staging, err) || err)
    throw std::runtime_error(fmt::format("cannot create output directory '{}': {}", staging.string(), err ? err.message() : "unknown error"));
  StagedDirectory d;
  d.target_ = std::move(target);
  d.overwrite_ = overwrite;
  d.staging_ = staging;
  d.lock_fd_ = lock_staging(d.staging_, d.target_);
  write_marker(d.staging_);
  return d;
}

StagedDirectory StagedDirectory::resume(fs::path target, bool shared) {
  const fs::path staging = resumable_staging(target);
  if (!fs::is_directory(staging))
    throw std::runtime_error(fmt::format("no interrupted run of '{}' to resume (no {})", target.string(), staging.string()));
  if (fs::exists(target)) throw std::runtime_error(fmt::format("'{}' exists already: that run has finished", target.string()));
  const int lock = lock_staging(staging, target, shared ? LOCK_SH : LOCK_EX);
  if (!fs::exists(staging / resumable_marker)) {
    if (!shared) fs::remove_all(staging);  // a share never removes what others may be setting up
    ::close(lock);
    throw std::runtime_error(fmt::format("nothing to resume in '{}': the run stopped before its first checkpoint; start it again",
                                         staging.string()));
  }
  StagedDirectory d;
  d.target_ = std::move(target);
  d.staging_ = staging;
  d.lock_fd_ = lock;
  d.keep_on_failure_ = true;
  d.shared_ = shared;
  return d;
}

void StagedDirectory::share() {
  if (lock_fd_ >= 0) ::flock(lock_fd_, LOCK_SH);  // a downgrade never waits
}

void StagedDirectory::take_back() {
  if (lock_fd_ >= 0 && ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0)
    throw std::runtime_error(fmt::format("another dustagg process still works on '{}' ({} is locked)", target_.string(),
                                         (staging_ / ".lock").string()));
}

void StagedDirectory::release() {
  mark_resumable();
  if (lock_fd_ >= 0) ::close(lock_fd_), lock_fd_ = -1;
  shared_ = true;
}

void StagedDirectory::mark_resumable() {
  if (keep_on_failure_ || lock_fd_ < 0) return;  // once; only resumable directories
  std::ofstream(staging_ / resumable_marker) << "";
  keep_on_failure_ = true;
}

StagedDirectory::StagedDirectory(StagedDirectory&& other) noexcept
    : target_(std::move(other.target_)), staging_(std::move(other.staging_)), overwrite_(other.overwrite_),
      committed_(other.committed_), keep_on_failure_(other.keep_on_failure_), shared_(other.shared_), lock_fd_(other.lock_fd_) {
  other.committed_ = true;  // the moved-from object owns nothing
  other.lock_fd_ = -1;
}

StagedDirectory::~StagedDirectory() {
  if (!committed_ && !keep_on_failure_ && !staging_.empty()) {
    std::error_code err;
    fs::remove_all(staging_, err);
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void StagedDirectory::commit() {
  if (shared_) throw std::logic_error("a worker's share of a staging directory cannot commit it");
  std::error_code err;
  fs::remove(staging_ / resumable_marker, err);
  if (lock_fd_ >= 0) fs::remove(staging_ / ".lock", err);  // still held through the descriptor until closed
  // An output being replaced stays whole until the new one is: the two are exchanged in one step, then
  // the old one (now at the staging path) is removed.
  const bool replacing = overwrite_ && fs::exists(target_);
  if (replacing && ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(staging_, err);
  } else {
    if (replacing) fs::remove_all(target_, err);  // a file system without the exchange: a brief gap
    fs::rename(staging_, target_, err);
    if (err) {
      keep_on_failure_ = true;  // the finished output stays where it was written
      throw std::runtime_error(fmt::format("cannot move the finished output to '{}' ({}); it is in '{}'", target_.string(),
                                           err.message(), staging_.string()));
    }
  }
  committed_ = true;
  if (lock_fd_ >= 0) ::close(lock_fd_), lock_fd_ = -1;
}

StagedFile::StagedFile(fs::path target, bool overwrite) : target_(std::move(target)) {
  if (fs::exists(target_) && !overwrite)
    throw std::runtime_error(fmt::format("output file '{}' exists; choose another or pass --overwrite", target_.string()));
  if (fs::is_directory(target_))
    throw std::runtime_error(fmt::format("output file '{}' is a directory; refusing to replace it", target_.string()));
  const fs::path parent = fs::absolute(target_).parent_path();
  if (!fs::is_directory(parent) || ::access(parent.c_str(), W_OK) != 0)
    throw std::runtime_error(fmt::format("cannot write '{}': directory '{}' is missing or not writable",
                                         target_.string(), parent.string()));
  staging_ = parent / fmt::format(".{}.partial-{}", target_.filename().string(), ::getpid());
  // Create the staging file once, so that an unwritable place is reported now, naming the user's path
  // (not later by a library, naming the hidden staging file); the writer then creates it anew.
  const int fd = ::open(staging_.c_str(), O_CREAT | O_WRONLY | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write '{}': {}", target_.string(), std::strerror(errno)));
  ::close(fd);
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

void write_text_file(const fs::path& path, const std::string& text) {
  StagedFile staged(path, /*overwrite=*/true);
  {
    std::ofstream file(staged.staging());
    file << text;
    if (!file) throw std::runtime_error(fmt::format("cannot write '{}'", path.string()));
  }
  staged.commit();
}

}  // namespace dustagg
