#include "erode_workers.hpp"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <map>
#include <sched.h>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "kokkos/kokkos_engines.hpp"

extern char** environ;

namespace dustagg::app {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t stop_signal = 0;
void remember_signal(int signal) { stop_signal = signal; }

struct Worker {
  pid_t pid = 0;
  int launch = -1;
  std::chrono::steady_clock::time_point started;
};

// This process's environment, with a worker's device and thread count: worker k of a node with G GPUs
// gets device k mod G (Kokkos reads KOKKOS_DEVICE_ID); OpenMP threads share the cores among the workers
// unless OMP_NUM_THREADS says otherwise.
std::vector<std::string> worker_environment(int slot, int jobs) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "KOKKOS_DEVICE_ID=", 17) != 0) env.emplace_back(*e);
  const int devices = kokkos_device_count();
  if (devices > 0) env.push_back(fmt::format("KOKKOS_DEVICE_ID={}", slot % devices));
  if (!std::getenv("OMP_NUM_THREADS")) env.push_back(fmt::format("OMP_NUM_THREADS={}", std::max(1, usable_cores() / jobs)));
  return env;
}

// `dustagg erode --output DIR --task I`, its output appended to DIR/launches/I.log.
pid_t start_worker(const SweepWork& work, int launch, int slot, int jobs) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string target = fs::absolute(work.dir.target()).string(), task = std::to_string(launch);
  const std::string log = (work.path() / "launches" / fmt::format("{}.log", launch)).string();
  std::vector<std::string> args{exe, "erode", "--output", target, "--task", task};
  std::vector<std::string> env = worker_environment(slot, jobs);
  std::vector<char*> argv, envp;
  for (std::string& a : args) argv.push_back(a.data());
  for (std::string& e : env) envp.push_back(e.data());
  argv.push_back(nullptr), envp.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, exe.c_str(), &files, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&files);
  if (error != 0) throw std::runtime_error(fmt::format("cannot start a worker ({}): {}", exe, std::strerror(error)));
  return pid;
}

std::string duration_text(double seconds) {
  const long s = std::lround(seconds);
  return s >= 3600 ? fmt::format("{}h{:02}m", s / 3600, s / 60 % 60) : fmt::format("{}m{:02}s", s / 60, s % 60);
}

// One line per worker and a total; the ETA assumes the runs left cost what those finished here did.
void print_progress(const SweepWork& work, const std::vector<Worker>& workers, double elapsed_s, std::size_t finished_here,
                    double finished_wall_s) {
  std::size_t done = 0, running = 0, runs = 0;
  const std::vector<LaunchStatus> statuses = work.statuses();
  for (const LaunchStatus& s : statuses) {
    const std::size_t size = work.plan.launches[s.launch].size();
    runs += size;
    done += size - s.runs_left.size();
    if (s.state == LaunchState::running) running += s.runs_left.size();
  }
  for (const Worker& w : workers)  // started, not yet claimed
    if (w.pid != 0 && statuses[w.launch].state != LaunchState::running) running += statuses[w.launch].runs_left.size();
  const std::size_t pending = runs - done - running;
  const std::string eta = finished_here > 0 ? fmt::format(", ETA {}", duration_text(finished_wall_s / static_cast<double>(finished_here) *
                                                                                    static_cast<double>(pending + running) /
                                                                                    static_cast<double>(workers.size())))
                                            : "";
  std::fprintf(stderr, "dustagg erode: %zu done, %zu running, %zu pending of %zu runs; elapsed %s%s\n", done, running, pending, runs,
               duration_text(elapsed_s).c_str(), eta.c_str());
  for (std::size_t k = 0; k < workers.size(); ++k) {
    if (workers[k].pid == 0) continue;
    const LaunchStatus& s = statuses[workers[k].launch];
    const std::string clock = s.record ? describe_clock(s.record->clock) : "";
    std::fprintf(stderr, "  worker %zu: launch %d (%s): %s\n", k + 1, s.launch, fmt::format("{}", fmt::join(s.runs_left, ", ")).c_str(),
                 clock.empty() ? "starting" : clock.c_str());
  }
}

}  // namespace

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

PoolOutcome run_worker_pool(const SweepWork& work, int jobs, double report_every_s) {
  std::vector<int> queue;
  for (const LaunchStatus& s : work.statuses())
    if (s.state != LaunchState::done) queue.push_back(s.launch);
  struct sigaction action {}, old_int {}, old_term {};
  action.sa_handler = remember_signal;
  sigaction(SIGINT, &action, &old_int);
  sigaction(SIGTERM, &action, &old_term);
  stop_signal = 0;

  std::vector<Worker> workers(static_cast<std::size_t>(std::max(1, std::min<int>(jobs, static_cast<int>(queue.size())))));
  const auto started = std::chrono::steady_clock::now();
  if (!(report_every_s > 0.0)) report_every_s = ::isatty(STDERR_FILENO) ? 10.0 : 60.0;
  double last_report_s = 0.0, finished_wall_s = 0.0;  // the first report after report_every_s
  std::size_t next = 0, finished_here = 0, busy = 0;
  PoolOutcome outcome;
  const auto elapsed = [&started] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  while (true) {
    for (std::size_t k = 0; k < workers.size() && !stop_signal; ++k)
      if (workers[k].pid == 0 && next < queue.size()) {
        workers[k] = {start_worker(work, queue[next], static_cast<int>(k), jobs), queue[next], std::chrono::steady_clock::now()};
        ++next, ++busy;
      }
    if (busy == 0) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0) {
      for (Worker& w : workers) {
        if (w.pid != pid) continue;
        const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w.started).count();
        const std::string log = (work.path() / "launches" / fmt::format("{}.log", w.launch)).string();
        const LaunchStatus s = work.status(w.launch);
        if (s.state == LaunchState::done) {
          ++finished_here, finished_wall_s += wall_s;
          std::fprintf(stderr, "dustagg erode: launch %d finished (%s)\n", w.launch, duration_text(wall_s).c_str());
        } else {
          ++outcome.not_finished;
          const std::string why = WIFSIGNALED(status) ? fmt::format("its worker was killed by signal {}", WTERMSIG(status))
                                  : s.state == LaunchState::failed ? s.record->error
                                                                   : fmt::format("its worker exited with {}", WEXITSTATUS(status));
          std::fprintf(stderr, "dustagg erode: launch %d did not finish: %s (log: %s); it is left for --resume\n", w.launch,
                       why.c_str(), log.c_str());
        }
        w.pid = 0, --busy;
      }
      continue;
    }
    if (stop_signal) {
      if (!outcome.interrupted)
        for (const Worker& w : workers)
          if (w.pid != 0) ::kill(w.pid, SIGTERM);
      outcome.interrupted = true;
    } else if (elapsed() - last_report_s >= report_every_s) {
      last_report_s = elapsed();
      print_progress(work, workers, last_report_s, finished_here, finished_wall_s);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  outcome.interrupted = stop_signal != 0;
  outcome.not_finished += queue.size() - next;
  return outcome;
}

}  // namespace dustagg::app
