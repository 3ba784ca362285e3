#include "io/h5md_writer.hpp"

#include <algorithm>
#include <hdf5.h>
#include <stdexcept>
#include <fmt/format.h>

#include "io/hdf5_util.hpp"
#include "version.hpp"

namespace dustagg {
namespace {

void check(herr_t status, const char* what) {
  if (status < 0) throw std::runtime_error(fmt::format("HDF5 error while writing {}", what));
}
hid_t check_id(hid_t id, const char* what) {
  if (id < 0) throw std::runtime_error(fmt::format("HDF5 error while creating {}", what));
  return id;
}

// One attribute of the given type and shape (no extents: a scalar).
void write_attribute(hid_t object, const char* name, hid_t type, const std::vector<hsize_t>& shape, const void* data) {
  const hid_t space = shape.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(shape.size()), shape.data(), nullptr);
  const hid_t attr = check_id(H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, data), name);
  H5Aclose(attr);
  H5Sclose(space);
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  write_attribute(object, name, type, {}, value.c_str());
  H5Tclose(type);
}

template <class T>
void write_scalar_attribute(hid_t object, const char* name, hid_t type, T value) {
  write_attribute(object, name, type, {}, &value);
}

// An array of fixed-length strings, as H5MD's box/boundary (one entry per dimension).
void write_strings_attribute(hid_t object, const char* name, const std::vector<std::string>& values) {
  std::size_t width = 1;
  for (const std::string& v : values) width = std::max(width, v.size() + 1);
  std::vector<char> buffer(width * values.size(), '\0');
  for (std::size_t k = 0; k < values.size(); ++k) std::copy(values[k].begin(), values[k].end(), buffer.begin() + k * width);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, width);
  write_attribute(object, name, type, {values.size()}, buffer.data());
  H5Tclose(type);
}

template <class T>
void write_array_attribute(hid_t object, const char* name, hid_t type, const std::vector<T>& values) {
  write_attribute(object, name, type, {values.size()}, values.data());
}

// Objects carry no creation times, so the same run writes the same bytes (reproducible files).
hid_t make_group(hid_t parent, const char* name) {
  const hid_t props = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(props, false);
  const hid_t group = check_id(H5Gcreate2(parent, name, H5P_DEFAULT, props, H5P_DEFAULT), name);
  H5Pclose(props);
  return group;
}

// An extendible dataset of frames: shape [0, frame_shape...], chunked one frame at a time.
hid_t make_frames_dataset(hid_t group, const char* name, hid_t type, const std::vector<hsize_t>& frame_shape) {
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{1};
  for (hsize_t extent : frame_shape) {
    dims.push_back(extent);
    max_dims.push_back(extent);
    chunk.push_back(extent);
  }
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data());
  const hid_t props = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data());
  H5Pset_obj_track_times(props, false);
  const hid_t dataset = check_id(H5Dcreate2(group, name, type, space, H5P_DEFAULT, props, H5P_DEFAULT), name);
  H5Pclose(props);
  H5Sclose(space);
  return dataset;
}

void append_frame(hid_t dataset, hid_t type, hsize_t frame, const std::vector<hsize_t>& frame_shape, const void* data) {
  std::vector<hsize_t> dims{frame + 1}, start{frame}, count{1};
  for (hsize_t extent : frame_shape) {
    dims.push_back(extent);
    start.push_back(0);
    count.push_back(extent);
  }
  check(H5Dset_extent(dataset, dims.data()), "dataset extent");
  const hid_t file_space = H5Dget_space(dataset);
  H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t memory_space = H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr);
  check(H5Dwrite(dataset, type, memory_space, file_space, H5P_DEFAULT, data), "frame");
  H5Sclose(memory_space);
  H5Sclose(file_space);
}

}  // namespace

H5mdWriter::H5mdWriter(const std::string& path, std::size_t n_particles, const RunParameters& parameters)
    : n_particles_(n_particles) {
  hdf5::report_errors_as_exceptions();
  file_ = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw std::runtime_error(fmt::format("cannot create HDF5 file '{}'", path));

  const hid_t h5md = make_group(file_, "h5md");
  write_array_attribute(h5md, "version", H5T_NATIVE_INT, std::vector<int>{1, 1});
  const hid_t creator = make_group(h5md, "creator");
  write_string_attribute(creator, "name", "dustagg");
  write_string_attribute(creator, "version", version_string);
  const hid_t author = make_group(h5md, "author");
  write_string_attribute(author, "name", "dustagg user");
  H5Gclose(author);
  H5Gclose(creator);
  H5Gclose(h5md);

  const hid_t particles = make_group(file_, "particles");
  const hid_t all = make_group(particles, "all");
  const hid_t box = make_group(all, "box");
  // H5MD 1.1: dimension a scalar integer, boundary one string per dimension (no periodicity in this model).
  write_scalar_attribute(box, "dimension", H5T_NATIVE_INT, 3);
  write_strings_attribute(box, "boundary", {"none", "none", "none"});
  H5Gclose(box);
  const unsigned long long n = n_particles;
  particle_series_.push_back(create_series(all, "position", {n, 3}, "m"));
  particle_series_.push_back(create_series(all, "velocity", {n, 3}, "m s-1"));
  particle_series_.push_back(create_series(all, "angular_velocity", {n, 3}, "rad s-1"));
  particle_series_.push_back(create_series(all, "orientation", {n, 4}, ""));  // quaternion (w, x, y, z)
  H5Gclose(all);
  H5Gclose(particles);

  const hid_t observables = make_group(file_, "observables");
  const hid_t energy = make_group(observables, "energy");
  for (const auto& [name, value] : EnergyLedger{}.channels()) energy_series_.push_back(create_series(energy, name, {}, "J"));
  H5Gclose(energy);
  H5Gclose(observables);

  const hid_t params = make_group(file_, "parameters");
  for (const auto& [key, value] : parameters.text) write_string_attribute(params, key.c_str(), value);
  for (const auto& [key, value] : parameters.numbers) write_scalar_attribute(params, key.c_str(), H5T_NATIVE_DOUBLE, value);
  for (const auto& [key, value] : parameters.integers)
    write_scalar_attribute(params, key.c_str(), H5T_NATIVE_INT64, static_cast<std::int64_t>(value));
  H5Gclose(params);
}

H5mdWriter::H5mdWriter(H5mdWriter&& other) noexcept
    : file_(other.file_), n_particles_(other.n_particles_), frames_(other.frames_),
      particle_series_(std::move(other.particle_series_)), energy_series_(std::move(other.energy_series_)) {
  other.file_ = -1;
}

H5mdWriter::Series H5mdWriter::open_series(std::int64_t file, const std::string& path, std::uint64_t keep_frames) {
  Series s;
  s.group = H5Gopen2(file, path.c_str(), H5P_DEFAULT);
  if (s.group < 0) throw std::runtime_error(fmt::format("trajectory has no {}", path));
  s.step = H5Dopen2(s.group, "step", H5P_DEFAULT);
  s.time = H5Dopen2(s.group, "time", H5P_DEFAULT);
  s.value = H5Dopen2(s.group, "value", H5P_DEFAULT);
  const hid_t space = H5Dget_space(s.value);
  std::vector<hsize_t> dims(H5Sget_simple_extent_ndims(space));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  if (dims.empty() || dims[0] < keep_frames) throw std::runtime_error(fmt::format("trajectory {} has fewer frames than the checkpoint", path));
  s.frame_shape.assign(dims.begin() + 1, dims.end());
  // Drop the frames written after the checkpoint.
  dims[0] = keep_frames;
  const hsize_t frames[1] = {keep_frames};
  check(H5Dset_extent(s.value, dims.data()), "extent");
  check(H5Dset_extent(s.step, frames), "extent");
  check(H5Dset_extent(s.time, frames), "extent");
  return s;
}

H5mdWriter H5mdWriter::append(const std::string& path, std::uint64_t keep_frames) {
  H5mdWriter w;
  hdf5::report_errors_as_exceptions();
  w.file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (w.file_ < 0) throw std::runtime_error(fmt::format("cannot reopen trajectory '{}'", path));
  for (const char* name : {"position", "velocity", "angular_velocity", "orientation"})
    w.particle_series_.push_back(w.open_series(w.file_, std::string("particles/all/") + name, keep_frames));
  for (const auto& [name, value] : EnergyLedger{}.channels())
    w.energy_series_.push_back(w.open_series(w.file_, std::string("observables/energy/") + name, keep_frames));
  w.n_particles_ = w.particle_series_.front().frame_shape.at(0);
  w.frames_ = keep_frames;
  return w;
}

void H5mdWriter::flush() {
  if (file_ >= 0) check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
}

H5mdWriter::~H5mdWriter() {
  try {
    close();
  } catch (...) {
  }
}

H5mdWriter::Series H5mdWriter::create_series(std::int64_t parent, const char* name,
                                             std::vector<unsigned long long> frame_shape, const char* unit) {
  Series s;
  s.group = make_group(parent, name);
  s.step = make_frames_dataset(s.group, "step", H5T_NATIVE_INT64, {});
  s.time = make_frames_dataset(s.group, "time", H5T_NATIVE_DOUBLE, {});
  s.frame_shape = std::move(frame_shape);
  s.value = make_frames_dataset(s.group, "value", H5T_NATIVE_DOUBLE,
                                std::vector<hsize_t>(s.frame_shape.begin(), s.frame_shape.end()));
  if (*unit) write_string_attribute(s.value, "unit", unit);
  write_string_attribute(s.time, "unit", "s");
  return s;
}

void H5mdWriter::append(Series& s, std::int64_t step, double time_s, const double* data) {
  append_frame(s.step, H5T_NATIVE_INT64, frames_, {}, &step);
  append_frame(s.time, H5T_NATIVE_DOUBLE, frames_, {}, &time_s);
  append_frame(s.value, H5T_NATIVE_DOUBLE, frames_, std::vector<hsize_t>(s.frame_shape.begin(), s.frame_shape.end()),
               data);
}

void H5mdWriter::write_frame(std::int64_t step, double time_s, const Particles& particles, const EnergyLedger& energy) {
  if (file_ < 0) throw std::runtime_error("H5MD file already closed");
  if (particles.size() != n_particles_) throw std::runtime_error("particle count changed during an H5MD trajectory");
  std::vector<double> buffer;
  const auto flatten = [&](const std::vector<Vec3>& values) {
    buffer.clear();
    for (const Vec3& v : values) buffer.insert(buffer.end(), {v.x(), v.y(), v.z()});
    return buffer.data();
  };
  append(particle_series_[0], step, time_s, flatten(particles.position_m));
  append(particle_series_[1], step, time_s, flatten(particles.velocity_m_s));
  append(particle_series_[2], step, time_s, flatten(particles.angular_velocity_rad_s));
  buffer.clear();
  for (const Quat& q : particles.orientation) buffer.insert(buffer.end(), {q.w(), q.x(), q.y(), q.z()});
  append(particle_series_[3], step, time_s, buffer.data());
  const auto channels = energy.channels();
  for (std::size_t k = 0; k < channels.size(); ++k) append(energy_series_[k], step, time_s, &channels[k].second);
  ++frames_;
}

void H5mdWriter::close_series(Series& s) {
  H5Dclose(s.value);
  H5Dclose(s.time);
  H5Dclose(s.step);
  H5Gclose(s.group);
}

void H5mdWriter::close() {
  if (file_ < 0) return;
  for (Series& s : particle_series_) close_series(s);
  for (Series& s : energy_series_) close_series(s);
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "flush");
  H5Fclose(file_);
  file_ = -1;
}

}  // namespace dustagg
