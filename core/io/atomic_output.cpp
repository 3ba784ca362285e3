#include "io/atomic_output.hpp"

#include <fmt/format.h>
#include <stdexcept>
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

StagedDirectory::~StagedDirectory() {
  if (!committed_) {
    std::error_code err;
    fs::remove_all(staging_, err);
  }
}

void StagedDirectory::commit() {
  if (overwrite_ && fs::exists(target_)) fs::remove_all(target_);
  fs::rename(staging_, target_);
  committed_ = true;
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
