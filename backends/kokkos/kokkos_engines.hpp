// The Kokkos backends of this build, and the Kokkos runtime they need.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/engine.hpp"

namespace dustagg {

// "kokkos-serial", "kokkos-openmp", "kokkos-cuda", "kokkos-hip": those the Kokkos in use has.
std::vector<std::string> kokkos_backends();

// The GPUs this build's device backend can use (those visible to this process); 0 without one.
int kokkos_device_count();

struct KokkosSettings {
  int threads = 0;  // host threads of kokkos-openmp; 0: Kokkos's default (OMP_NUM_THREADS, else every core)
  int device = -1;  // the GPU of kokkos-cuda or kokkos-hip among those visible; -1: Kokkos's default
};

// Kokkos for the life of a program: every main that may make a Kokkos engine holds one. Kokkos starts
// with the session's settings when the first Kokkos engine is made (a reference run then never needs a
// GPU), or at start(), and is finalised when the session ends, after the program's engines are gone.
class KokkosSession {
 public:
  explicit KokkosSession(KokkosSettings settings = {});
  ~KokkosSession();
  KokkosSession(const KokkosSession&) = delete;
  KokkosSession& operator=(const KokkosSession&) = delete;
  void configure(KokkosSettings settings);  // before Kokkos starts (main's parsed options)
  void start();  // now, for programs that use Kokkos directly (tests, benchmarks)

 private:
  KokkosSettings settings_;
  bool started_here_ = false;
};

// Throws std::invalid_argument for an unknown backend or an effect set that is not compiled in, and
// std::logic_error outside a KokkosSession (Kokkos would never be finalised).
std::unique_ptr<Engine> make_kokkos_engine(const std::string& backend, const EngineConfig& config, const Particles& particles);

}  // namespace dustagg
