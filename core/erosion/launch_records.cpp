#include "erosion/launch_records.hpp"

#include <cstdlib>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/file.h>
#include <unistd.h>

#include "io/atomic_output.hpp"

namespace dustagg {

namespace fs = std::filesystem;

namespace {

fs::path launch_file(const fs::path& sweep_dir, int launch, const char* suffix) {
  return sweep_dir / "launches" / fmt::format("{}.{}", launch, suffix);
}

std::string env_or_empty(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

nlohmann::json to_json(const LaunchRecord& r) {
  return {{"host", r.worker.host}, {"pid", r.worker.pid}, {"slurm_job", r.worker.slurm_job}, {"runs", r.run},
          {"barrage", r.clock.barrage}, {"barrages", r.clock.barrages}, {"steps", r.clock.steps},
          {"simulated_s", r.clock.simulated_s}, {"max_duration_s", r.clock.max_duration_s}, {"wall_s", r.clock.wall_s},
          {"error", r.error}};
}

// A record another process is rewriting, or one a crash cut short, reads as nothing rather than failing.
std::optional<LaunchRecord> read_record(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return std::nullopt;
  LaunchRecord r;
  r.worker.host = j.value("host", ""), r.worker.pid = j.value("pid", 0L), r.worker.slurm_job = j.value("slurm_job", "");
  r.run = j.value("runs", "");
  r.clock.barrage = j.value("barrage", 1), r.clock.barrages = j.value("barrages", 1), r.clock.steps = j.value("steps", std::int64_t{0});
  r.clock.simulated_s = j.value("simulated_s", 0.0), r.clock.max_duration_s = j.value("max_duration_s", 0.0);
  r.clock.wall_s = j.value("wall_s", 0.0);
  r.error = j.value("error", "");
  return r;
}

// Replaced atomically: a reader sees the old record or the new one.
void write_record(const fs::path& path, const LaunchRecord& r) { write_text_file(path, to_json(r).dump() + "\n"); }

}  // namespace

LaunchWorker LaunchWorker::this_process() {
  LaunchWorker w;
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  w.host = host;
  w.pid = static_cast<long>(::getpid());
  const std::string array_job = env_or_empty("SLURM_ARRAY_JOB_ID"), array_task = env_or_empty("SLURM_ARRAY_TASK_ID");
  w.slurm_job = !array_job.empty() ? array_job + "_" + array_task : env_or_empty("SLURM_JOB_ID");
  return w;
}

std::string LaunchWorker::describe() const {
  return fmt::format("host {} pid {}{}", host, pid, slurm_job.empty() ? "" : fmt::format(" (Slurm job {})", slurm_job));
}

std::optional<LaunchClaim> LaunchClaim::claim(const fs::path& sweep_dir, int launch, const std::string& runs) {
  fs::create_directories(sweep_dir / "launches");
  const fs::path lock = launch_file(sweep_dir, launch, "lock");
  const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open the lock of launch {} ('{}')", launch, lock.string()));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return std::nullopt;
  }
  LaunchClaim c;
  c.dir_ = sweep_dir, c.launch_ = launch, c.fd_ = fd;
  c.record_.worker = LaunchWorker::this_process();
  c.record_.run = runs;
  write_record(launch_file(sweep_dir, launch, "running.json"), c.record_);
  return c;
}

LaunchClaim::LaunchClaim(LaunchClaim&& other) noexcept
    : dir_(std::move(other.dir_)), launch_(other.launch_), fd_(other.fd_), record_(std::move(other.record_)) {
  other.fd_ = -1;
}

LaunchClaim::~LaunchClaim() {
  if (fd_ >= 0) ::close(fd_);
}

void LaunchClaim::report(const LaunchClock& clock) {
  record_.clock = clock;
  write_record(launch_file(dir_, launch_, "running.json"), record_);
}

void LaunchClaim::failed(const std::string& error) {
  record_.error = error;
  write_record(launch_file(dir_, launch_, "failed.json"), record_);
  fs::remove(launch_file(dir_, launch_, "running.json"));
}

void LaunchClaim::finished() {
  fs::remove(launch_file(dir_, launch_, "running.json"));
  fs::remove(launch_file(dir_, launch_, "failed.json"));
}

std::string describe_clock(const LaunchClock& c) {
  if (c.steps == 0) return "";
  return fmt::format("{}{:.3g} of at most {:.3g} us simulated, {:.3g} steps/s",
                     c.barrages > 1 ? fmt::format("barrage {} of {}, ", c.barrage, c.barrages) : "", c.simulated_s * 1e6,
                     c.max_duration_s * 1e6, c.wall_s > 0.0 ? static_cast<double>(c.steps) / c.wall_s : 0.0);
}

const char* launch_state_name(LaunchState state) {
  switch (state) {
    case LaunchState::done: return "done";
    case LaunchState::running: return "running";
    case LaunchState::failed: return "failed";
    case LaunchState::interrupted: return "interrupted";
    case LaunchState::pending: return "pending";
  }
  return "?";
}

fs::path run_result_file(const fs::path& sweep_dir, const std::string& run_id) { return sweep_dir / "runs" / (run_id + ".json"); }

LaunchStatus launch_status(const fs::path& sweep_dir, const LaunchPlan& plan, int launch) {
  LaunchStatus s;
  s.launch = launch;
  for (const std::string& id : plan.launches.at(static_cast<std::size_t>(launch)))
    if (!fs::exists(run_result_file(sweep_dir, id))) s.runs_left.push_back(id);
  if (s.runs_left.empty()) {
    s.state = LaunchState::done;
    return s;
  }
  bool locked = false;
  const int fd = ::open(launch_file(sweep_dir, launch, "lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
    ::close(fd);
  }
  const auto running = read_record(launch_file(sweep_dir, launch, "running.json"));
  const auto failed = read_record(launch_file(sweep_dir, launch, "failed.json"));
  if (locked) s.state = LaunchState::running, s.record = running;
  else if (failed) s.state = LaunchState::failed, s.record = failed;
  else if (running) s.state = LaunchState::interrupted, s.record = running;  // its process died or was killed
  return s;
}

std::vector<LaunchStatus> launch_statuses(const fs::path& sweep_dir, const LaunchPlan& plan) {
  std::vector<LaunchStatus> out;
  for (std::size_t l = 0; l < plan.launches.size(); ++l) out.push_back(launch_status(sweep_dir, plan, static_cast<int>(l)));
  return out;
}

void remove_launch_locks(const fs::path& sweep_dir) {
  std::error_code err;
  for (const auto& entry : fs::directory_iterator(sweep_dir / "launches", err))
    if (entry.path().extension() == ".lock") fs::remove(entry.path(), err);
}

}  // namespace dustagg
