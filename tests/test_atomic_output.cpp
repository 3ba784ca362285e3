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
    staged.mark_resumable();
    EXPECT_FALSE(fs::exists(target));
  }  // dropped without commit (a failure) after a checkpoint: kept for --resume, still not under its name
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

TEST(AtomicOutput, FailureBeforeTheFirstCheckpointLeavesNothing) {
  const fs::path dir = fresh_dir("early"), target = dir / "run";
  {
    StagedDirectory staged = StagedDirectory::resumable(target, false);
    std::ofstream(staged.staging() / "trajectory.h5") << "first frame";
  }  // failed before anything could be resumed
  EXPECT_FALSE(fs::exists(target));
  EXPECT_FALSE(fs::exists(dir / ".run.partial"));
  // A staging directory a killed run left before its first checkpoint: not an interrupted run.
  fs::create_directories(dir / ".run.partial");
  std::ofstream(dir / ".run.partial" / ".lock") << "";
  try {
    StagedDirectory::resume(target);
    FAIL() << "resumed a run that had no checkpoint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to resume"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / ".run.partial"));
  fs::create_directories(dir / ".run.partial");
  StagedDirectory again = StagedDirectory::resumable(target, /*overwrite=*/false);  // not blocked by it
  again.commit();
  EXPECT_TRUE(fs::exists(target / output_marker));
  fs::remove_all(dir);
}

TEST(AtomicOutput, OverwriteReplacesOnlyDustaggOutputsWhole) {
  const fs::path dir = fresh_dir("overwrite"), mine = dir / "mine", theirs = dir / "theirs";
  fs::create_directories(theirs);
  std::ofstream(theirs / "thesis.tex") << "weeks of work";
  EXPECT_THROW(StagedDirectory(theirs, /*overwrite=*/true), std::runtime_error);
  EXPECT_TRUE(fs::exists(theirs / "thesis.tex"));
  {
    StagedDirectory first(mine, false);
    std::ofstream(first.staging() / "old.txt") << "old";
    first.commit();
  }
  std::ofstream(mine / "input.toml") << "scene";
  EXPECT_THROW(StagedDirectory(mine, true, {mine / "input.toml"}), std::runtime_error);  // an input of the run inside
  StagedDirectory second(mine, true, {dir / "elsewhere.toml"});
  std::ofstream(second.staging() / "new.txt") << "new";
  EXPECT_TRUE(fs::exists(mine / "old.txt"));  // the old output stays until the new one is complete
  second.commit();
  EXPECT_TRUE(fs::exists(mine / "new.txt"));
  EXPECT_FALSE(fs::exists(mine / "old.txt"));
  std::size_t entries = 0;
  for (const auto& entry : fs::directory_iterator(dir)) entries += entry.path().filename().string().rfind(".mine", 0) == 0;
  EXPECT_EQ(entries, 0u) << "a staging or replaced directory was left beside the output";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dustagg
