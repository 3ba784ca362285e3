// A Kokkos Tools library that times every kernel of a run by name: load it into any dustagg program
// (KOKKOS_TOOLS_LIBS on Kokkos 4, KOKKOS_PROFILE_LIBRARY on Kokkos 3) and it writes, when Kokkos is
// finalised, one CSV row per kernel name (calls and seconds) to the file named by DUSTAGG_KERNEL_TIMES
// (written whole under a temporary name, then renamed), or a table to stderr.
// Rows of kind "kernel" are parallel_for/reduce/scan regions; "copy" the deep copies; "fence" the fences
// called outside a kernel; "host" the rest of the time between initialisation and finalisation (the
// engine's host code, the driver's checks, output); "total" that whole time.
// It asks Kokkos to fence after every kernel, so on a GPU a kernel's time is its run, not its launch.
// bench/thread_scaling.sh uses it to find which passes do not divide among OpenMP threads.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Totals {
  std::uint64_t calls = 0;
  double seconds = 0.0;
};

struct Open {
  std::string key;  // "kind,name"
  Clock::time_point start;
};

Clock::time_point started;
std::map<std::string, Totals> totals;  // by "kind,name"
std::vector<Open> open_regions;        // kernels, copies and fences under way, innermost last
double timed_seconds = 0.0;            // outermost regions only, so nothing is counted twice

std::string quoted(const char* name) {
  std::string out = "\"";
  for (const char* c = name; *c; ++c) out += (*c == '"') ? std::string("\"\"") : std::string(1, *c);
  return out + "\"";
}

void begin(const char* kind, const char* name, std::uint64_t* id) {
  open_regions.push_back({std::string(kind) + "," + quoted(name), Clock::now()});
  if (id) *id = open_regions.size() - 1;
}

void end() {
  const Open region = open_regions.back();
  open_regions.pop_back();
  const double seconds = std::chrono::duration<double>(Clock::now() - region.start).count();
  Totals& t = totals[region.key];
  ++t.calls;
  t.seconds += seconds;
  if (open_regions.empty()) timed_seconds += seconds;
}

void write_rows(std::FILE* out, double total_seconds) {
  std::fprintf(out, "kind,name,calls,seconds\n");
  for (const auto& [key, t] : totals) std::fprintf(out, "%s,%llu,%.9f\n", key.c_str(), (unsigned long long)t.calls, t.seconds);
  std::fprintf(out, "host,\"outside kernels, copies and fences\",1,%.9f\n", total_seconds - timed_seconds);
  std::fprintf(out, "total,\"initialise to finalise\",1,%.9f\n", total_seconds);
}

void report() {
  const double total_seconds = std::chrono::duration<double>(Clock::now() - started).count();
  const char* path = std::getenv("DUSTAGG_KERNEL_TIMES");
  if (!path || !*path) {
    write_rows(stderr, total_seconds);
    return;
  }
  const std::string temporary = std::string(path) + ".part";
  std::FILE* out = std::fopen(temporary.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "kernel times: cannot write %s\n", temporary.c_str());
    return;
  }
  write_rows(out, total_seconds);
  if (std::fclose(out) != 0 || std::rename(temporary.c_str(), path) != 0) {
    std::fprintf(stderr, "kernel times: cannot write %s\n", path);
    std::remove(temporary.c_str());
  }
}

}  // namespace

// The Kokkos Tools interface (names and signatures fixed by Kokkos; unused arguments unnamed).
extern "C" {

struct Kokkos_Tools_ToolSettings {
  bool requires_global_fencing;
  bool padding[255];
};

struct Kokkos_Tools_SpaceHandle {
  char name[64];
};

void kokkosp_init_library(const int, const std::uint64_t, const std::uint32_t, void*) { started = Clock::now(); }
void kokkosp_finalize_library() { report(); }
void kokkosp_request_tool_settings(const std::uint32_t, Kokkos_Tools_ToolSettings* settings) {
  settings->requires_global_fencing = true;
}

void kokkosp_begin_parallel_for(const char* name, const std::uint32_t, std::uint64_t* id) { begin("kernel", name, id); }
void kokkosp_begin_parallel_reduce(const char* name, const std::uint32_t, std::uint64_t* id) { begin("kernel", name, id); }
void kokkosp_begin_parallel_scan(const char* name, const std::uint32_t, std::uint64_t* id) { begin("kernel", name, id); }
void kokkosp_end_parallel_for(const std::uint64_t) { end(); }
void kokkosp_end_parallel_reduce(const std::uint64_t) { end(); }
void kokkosp_end_parallel_scan(const std::uint64_t) { end(); }

void kokkosp_begin_fence(const char* name, const std::uint32_t, std::uint64_t* id) { begin("fence", name, id); }
void kokkosp_end_fence(const std::uint64_t) { end(); }

void kokkosp_begin_deep_copy(Kokkos_Tools_SpaceHandle, const char* destination, const void*, Kokkos_Tools_SpaceHandle,
                             const char*, const void*, std::uint64_t) {
  begin("copy", destination, nullptr);
}
void kokkosp_end_deep_copy() { end(); }

}  // extern "C"
