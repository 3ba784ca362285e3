// Output directories appear whole or not at all, and a resumable one is worked on by one process only.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "io/atomic_output.hpp"

namespace dustagg {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(AtomicOutput, ResumableDirectoryAppearsOnlyOnCommit) {
  const fs::path dir = fresh_dir("staged"), target = dir / "run";
  {
    StagedDirectory staged = StagedDirectory::resumable(target, false);
    std::ofstream(staged.staging() / "result.txt") << "half";
    EXPECT_FALSE(fs::exists(target));
  }  // dropped without commit (a failure): kept for --resume, still not under its name
  EXPECT_FALSE(fs::exists(target));
  StagedDirectory resumed = StagedDirectory::resume(target);
  EXPECT_TRUE(fs::exists(resumed.staging() / "result.txt"));
  resumed.commit();
  EXPECT_TRUE(fs::exists(target / "result.txt"));
  EXPECT_FALSE(fs::exists(target / ".lock"));
  fs::remove_all(dir);
}

TEST(AtomicOutput, SecondProcessOnTheSameResumableDirectoryIsRefused) {
  const fs::path dir = fresh_dir("locked"), target = dir / "sweep";
  StagedDirectory first = StagedDirectory::resumable(target, false);
  // A second open of the lock conflicts even within one process (flock locks open files).
  try {
    StagedDirectory::resume(target);
    FAIL() << "resuming a directory another owner holds was allowed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("another dustagg process"), std::string::npos) << e.what();
  }
  EXPECT_THROW(StagedDirectory::resumable(target, /*overwrite=*/true), std::runtime_error);  // nor wiped under it
  EXPECT_TRUE(fs::is_directory(first.staging()));
  first.commit();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dustagg
