// Output directories that appear whole or not at all: everything is written into a hidden staging
// directory beside the target, which is renamed onto the target only by commit(). If the run fails
// (an exception, a signal ending the process before commit) no directory that looks complete is left.
#pragma once

#include <filesystem>

namespace dustagg {

class StagedDirectory {
 public:
  // Throws std::runtime_error if `target` exists and overwrite is false, or if its parent cannot
  // be written.
  StagedDirectory(std::filesystem::path target, bool overwrite);
  // A resumable run stages into .NAME.partial (no process id), which survives a failure or a kill with
  // its last checkpoint; `resume` reopens it. Both hold an exclusive lock while the object lives, so a
  // second process working on the same directory is refused.
  static StagedDirectory resumable(std::filesystem::path target, bool overwrite);
  static StagedDirectory resume(std::filesystem::path target);
  StagedDirectory(StagedDirectory&& other) noexcept;
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();

 private:
  StagedDirectory() = default;
  std::filesystem::path target_, staging_;
  bool overwrite_ = false;
  bool committed_ = false;
  bool keep_on_failure_ = false;
  int lock_fd_ = -1;  // resumable directories: the lock on .lock inside the staging directory
};

// The same for a single file: written as a hidden file beside the target, renamed by commit().
class StagedFile {
 public:
  // Throws std::runtime_error if `target` exists and overwrite is false, or if its directory is missing
  // or not writable.
  StagedFile(std::filesystem::path target, bool overwrite);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  void commit();

 private:
  std::filesystem::path target_, staging_;
  bool committed_ = false;
};

}  // namespace dustagg
