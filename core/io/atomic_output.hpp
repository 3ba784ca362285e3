// Output directories that appear whole or not at all: everything is written into a hidden staging
// directory beside the target, which is renamed onto the target only by commit(). If the run fails
// (an exception, a signal ending the process before commit) no directory that looks complete is left.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace dustagg {

// Every output directory dustagg writes holds this file, so that --overwrite replaces only what dustagg
// wrote and never a directory of the user's.
inline constexpr const char* output_marker = ".dustagg-output";

// Where a resumable output directory is staged until it is complete: .NAME.partial beside it.
std::filesystem::path resumable_staging(const std::filesystem::path& target);

class StagedDirectory {
 public:
  // Throws std::runtime_error if `target` exists and overwrite is false, or if its parent cannot be
  // written. With overwrite, an existing target is replaced (when the new output is complete, atomically)
  // only if dustagg wrote it (it holds output_marker), it is neither the current directory nor one of
  // its ancestors, and none of the run's `inputs` lies inside it; otherwise the constructor throws,
  // naming the target and the reason, before any work is done.
  StagedDirectory(std::filesystem::path target, bool overwrite, const std::vector<std::filesystem::path>& inputs = {});
  // A resumable run stages into .NAME.partial (no process id), which survives a failure or a kill once
  // it holds something to resume from (mark_resumable: a checkpoint, a finished run); before that a
  // failure leaves nothing, and a staging directory left by a kill is not an interrupted run: the next
  // run replaces it and `resume` refuses it. `resume` reopens a resumable one. Both hold an exclusive
  // lock while the object lives, so a second process working on the same directory is refused.
  // resume(target, shared = true) is a worker's share of it: a shared lock (other workers may hold one
  // too, a process that wants it alone may not), and no commit.
  static StagedDirectory resumable(std::filesystem::path target, bool overwrite,
                                   const std::vector<std::filesystem::path>& inputs = {});
  static StagedDirectory resume(std::filesystem::path target, bool shared = false);
  // While this process's workers run: share the lock with them, then take it back alone (throws when
  // another process still holds a share).
  void share();
  void take_back();
  // Leaves the directory to other processes (Slurm tasks started later): unlocked, kept, never committed here.
  void release();
  // The staging directory now holds what a resumed run continues from: keep it if this run fails.
  void mark_resumable();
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
  bool keep_on_failure_ = false;  // resumable directories, once mark_resumable was called
  bool shared_ = false;
  int lock_fd_ = -1;  // resumable directories: the lock on .lock inside the staging directory
};

// The same for a single file: written as a hidden file beside the target, renamed by commit().
class StagedFile {
 public:
  // Throws std::runtime_error if `target` exists and overwrite is false, if it is a directory, or if its
  // directory is missing or not writable.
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

// A whole text file replaced atomically (StagedFile); throws naming `path` when it cannot be written.
void write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace dustagg
