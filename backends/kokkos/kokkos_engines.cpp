#include "kokkos/kokkos_engines.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <stdexcept>

#include "kokkos_compat.hpp"

namespace dustagg {

// Defined by the per-space files compiled for this Kokkos.
#if defined(KOKKOS_ENABLE_SERIAL)
std::unique_ptr<Engine> make_kokkos_serial_engine(const EngineConfig& config, const Particles& particles);
#endif
#if defined(KOKKOS_ENABLE_OPENMP)
std::unique_ptr<Engine> make_kokkos_openmp_engine(const EngineConfig& config, const Particles& particles);
#endif
#if defined(KOKKOS_ENABLE_CUDA)
std::unique_ptr<Engine> make_kokkos_cuda_engine(const EngineConfig& config, const Particles& particles);
#endif
#if defined(KOKKOS_ENABLE_HIP)
std::unique_ptr<Engine> make_kokkos_hip_engine(const EngineConfig& config, const Particles& particles);
#endif

namespace {
using Factory = std::unique_ptr<Engine> (*)(const EngineConfig&, const Particles&);
const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> entries{
#if defined(KOKKOS_ENABLE_SERIAL)
      {"kokkos-serial", &make_kokkos_serial_engine},
#endif
#if defined(KOKKOS_ENABLE_OPENMP)
      {"kokkos-openmp", &make_kokkos_openmp_engine},
#endif
#if defined(KOKKOS_ENABLE_CUDA)
      {"kokkos-cuda", &make_kokkos_cuda_engine},
#endif
#if defined(KOKKOS_ENABLE_HIP)
      {"kokkos-hip", &make_kokkos_hip_engine},
#endif
  };
  return entries;
}
KokkosSession* current_session = nullptr;

}  // namespace

KokkosSession::KokkosSession(KokkosSettings settings) : settings_(settings) {
  if (current_session) throw std::logic_error("a program holds one KokkosSession");
  current_session = this;
}

KokkosSession::~KokkosSession() {
  if (started_here_ && Kokkos::is_initialized()) Kokkos::finalize();
  current_session = nullptr;
}

void KokkosSession::configure(KokkosSettings settings) {
  if (started_here_) throw std::logic_error("Kokkos settings changed after Kokkos started");
  settings_ = settings;
}

void KokkosSession::start() {
  if (Kokkos::is_initialized()) return;
  kokkos_compat::initialize(settings_.threads, settings_.device);
  started_here_ = true;
}

std::vector<std::string> kokkos_backends() {
  std::vector<std::string> names;
  for (const auto& entry : registry()) names.push_back(entry.first);
  return names;
}

int kokkos_device_count() {
#if !defined(KOKKOS_ENABLE_CUDA) && !defined(KOKKOS_ENABLE_HIP)
  return 0;
#elif KOKKOS_VERSION >= 40300
  return std::max(0, Kokkos::num_devices());
#elif defined(KOKKOS_ENABLE_CUDA)
  return static_cast<int>(Kokkos::Cuda::detect_device_count());
#else
  return static_cast<int>(Kokkos::HIP::detect_device_count());
#endif
}

std::unique_ptr<Engine> make_kokkos_engine(const std::string& backend, const EngineConfig& config, const Particles& particles) {
  for (const auto& [name, factory] : registry())
    if (name == backend) {
      if (!Kokkos::is_initialized()) {
        if (!current_session) throw std::logic_error("a Kokkos engine was asked for outside a KokkosSession (main holds one)");
        current_session->start();
      }
      return factory(config, particles);
    }
  throw std::invalid_argument(fmt::format("backend '{}' is not in this build (Kokkos backends: {})", backend,
                                          fmt::join(kokkos_backends(), ", ")));
}

}  // namespace dustagg
