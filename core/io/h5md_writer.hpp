// Trajectories in HDF5 following H5MD 1.1: /h5md (version, creator), /particles/all/{box, position,
// velocity, angular_velocity, orientation} as time series {step, time, value}, /observables/energy/*
// per channel, and /parameters holding everything needed to reproduce the run. Values are SI.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "state/energy.hpp"
#include "state/parameters.hpp"
#include "state/particles.hpp"

namespace dustagg {

class H5mdWriter {
 public:
  // Throws std::runtime_error if the file cannot be created.
  H5mdWriter(const std::string& path, std::size_t n_particles, const RunParameters& parameters);
  // Reopens a trajectory this writer made, keeping its first `keep_frames` frames (later ones are
  // dropped), to continue it after a resume.
  static H5mdWriter append(const std::string& path, std::uint64_t keep_frames);
  ~H5mdWriter();
  H5mdWriter(H5mdWriter&& other) noexcept;
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;

  void write_frame(std::int64_t step, double time_s, const Particles& particles, const EnergyLedger& energy);
  // Flushes and closes the file; further frames are an error.
  void close();
  void flush();
  std::uint64_t frames() const { return frames_; }

 private:
  struct Series {
    std::int64_t group, step, time, value;  // HDF5 identifiers
    std::vector<unsigned long long> frame_shape;  // shape of one frame's value
  };
  H5mdWriter() = default;
  Series open_series(std::int64_t file, const std::string& path, std::uint64_t keep_frames);
  Series create_series(std::int64_t parent, const char* name, std::vector<unsigned long long> frame_shape,
                       const char* unit);
  void append(Series& series, std::int64_t step, double time_s, const double* data);
  void close_series(Series& series);

  std::int64_t file_ = -1;
  std::size_t n_particles_ = 0;
  std::uint64_t frames_ = 0;
  std::vector<Series> particle_series_;  // position, velocity, angular_velocity, orientation
  std::vector<Series> energy_series_;    // one per ledger channel
};

}  // namespace dustagg
