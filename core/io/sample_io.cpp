#include "io/sample_io.hpp"

#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <hdf5.h>
#include <stdexcept>
#include <vector>

#include "generators/spatial_hash.hpp"
#include "io/h5md_writer.hpp"
#include "io/hdf5_util.hpp"
#include "version.hpp"

namespace dustagg {

void write_sample(const std::string& path, const Sample& sample, const Material& mat) {
  RunParameters params = sample.parameters;
  params.text.insert(params.text.end(), {{"command", "generate"}, {"kind", sample.kind}, {"material", mat.name},
                                         {"version", version_string}, {"units", "SI"}});
  params.integers.emplace_back("seed", static_cast<std::int64_t>(sample.seed));
  params.numbers.emplace_back("radius_m", mat.radius_m);
  if (sample.floor_y_m) params.numbers.emplace_back("floor_y_m", *sample.floor_y_m);
  H5mdWriter writer(path, sample.position_m.size(), params);
  Particles particles;
  for (const Vec3& p : sample.position_m) particles.add(p, Vec3::Zero());
  writer.write_frame(0, 0.0, particles, EnergyLedger{});
  writer.close();
}

using hdf5::Handle;
using hdf5::integer_attribute;
using hdf5::number_attribute;
using hdf5::string_attribute;

// Samples span micrometres to millimetres; a coordinate beyond a metre is a corrupted file.
constexpr double max_coordinate_m = 1.0;

Sample read_sample(const std::string& path, std::optional<long> frame) {
  const auto fail = [&](const std::string& why) { return std::runtime_error(fmt::format("'{}': {}", path, why)); };
  if (!std::filesystem::exists(path)) throw fail("no such file");
  hdf5::report_errors_as_exceptions();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw fail("not an HDF5 file (or truncated)");
  Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0) throw fail("cannot be opened as HDF5 (corrupt?)");
  if (H5Lexists(file.id, "h5md", H5P_DEFAULT) <= 0) throw fail("not an H5MD file (no /h5md group)");
  const char* dataset_path = "particles/all/position/value";
  if (H5Lexists(file.id, "particles", H5P_DEFAULT) <= 0 || H5Lexists(file.id, "particles/all", H5P_DEFAULT) <= 0 ||
      H5Lexists(file.id, "particles/all/position", H5P_DEFAULT) <= 0 ||
      H5Lexists(file.id, dataset_path, H5P_DEFAULT) <= 0)
    throw fail("no particles/all/position/value dataset");
  Handle dataset{H5Dopen2(file.id, dataset_path, H5P_DEFAULT), H5Dclose};
  Handle space{H5Dget_space(dataset.id), H5Sclose};
  hsize_t dims[3] = {0, 0, 0};
  if (H5Sget_simple_extent_ndims(space.id) != 3 || H5Sget_simple_extent_dims(space.id, dims, nullptr) != 3 || dims[2] != 3)
    throw fail("particles/all/position/value is not a [frames][particles][3] array");
  if (dims[0] == 0) throw fail("the trajectory has no frames");
  const long frames = static_cast<long>(dims[0]);
  const long wanted = frame.value_or(frames - 1);
  if (wanted < 0 || wanted >= frames) throw fail(fmt::format("has frames 0 to {}, frame {} was asked for", frames - 1, wanted));

  // Frame `wanted` of a [frames][particles][3] series, or of its scalar time (count 1).
  const auto read_frame = [&](const char* series, hsize_t per_frame) {
    Handle set{H5Dopen2(file.id, series, H5P_DEFAULT), H5Dclose};
    Handle set_space{H5Dget_space(set.id), H5Sclose};
    std::vector<double> values(per_frame);
    const int rank = per_frame == 1 ? 1 : 3;
    const hsize_t start[3] = {static_cast<hsize_t>(wanted), 0, 0}, count[3] = {1, dims[1], 3};
    H5Sselect_hyperslab(set_space.id, H5S_SELECT_SET, start, nullptr, count, nullptr);
    Handle memory{H5Screate_simple(rank, count, nullptr), H5Sclose};
    if (set.id < 0 || H5Dread(set.id, H5T_NATIVE_DOUBLE, memory.id, set_space.id, H5P_DEFAULT, values.data()) < 0)
      throw fail(fmt::format("{} cannot be read (corrupt or truncated)", series));
    return values;
  };
  const std::vector<double> buffer = read_frame(dataset_path, dims[1] * 3);

  Sample sample;
  sample.kind = "loaded";
  if (H5Lexists(file.id, "particles/all/position/time", H5P_DEFAULT) > 0)
    sample.time_s = read_frame("particles/all/position/time", 1).front();
  if (H5Lexists(file.id, "particles/all/velocity/value", H5P_DEFAULT) > 0) {
    const std::vector<double> v = read_frame("particles/all/velocity/value", dims[1] * 3);
    for (hsize_t i = 0; i < dims[1]; ++i) sample.velocity_m_s.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  }
  for (hsize_t i = 0; i < dims[1]; ++i) {
    const Vec3 p(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]);
    if (!p.allFinite()) throw fail(fmt::format("particle {} has a non-finite position", i));
    if (p.cwiseAbs().maxCoeff() > max_coordinate_m)
      throw fail(fmt::format("particle {} lies at ({:.3g}, {:.3g}, {:.3g}) m, beyond {} m of the origin: a corrupted file?", i, p.x(),
                             p.y(), p.z(), max_coordinate_m));
    sample.position_m.push_back(p);
  }
  if (H5Lexists(file.id, "parameters", H5P_DEFAULT) > 0) {
    Handle params{H5Gopen2(file.id, "parameters", H5P_DEFAULT), H5Gclose};
    if (auto kind = string_attribute(params.id, "kind")) sample.kind = *kind;
    if (auto seed = integer_attribute(params.id, "seed")) sample.seed = static_cast<std::uint64_t>(*seed);
    sample.floor_y_m = number_attribute(params.id, "floor_y_m");
    sample.radius_m = number_attribute(params.id, "radius_m");
  }
  return sample;
}

Sample read_sample_for_run(const std::string& path, const Material& mat) {
  Sample sample = read_sample(path);
  const auto fail = [&](const std::string& why) { return std::runtime_error(fmt::format("'{}': {}", path, why)); };
  if (sample.position_m.empty()) throw fail("holds no monomers");
  if (sample.radius_m && std::fabs(*sample.radius_m - mat.radius_m) > 1e-9 * mat.radius_m)
    throw fail(fmt::format("was made for monomers of radius {:.6g} m; the material '{}' has {:.6g} m", *sample.radius_m, mat.name,
                           mat.radius_m));
  SpatialHash hash(2.0 * mat.radius_m);
  std::vector<int> near;
  for (std::size_t i = 0; i < sample.position_m.size(); ++i) {
    hash.neighbours(sample.position_m[i], mat.radius_m, near);
    if (!near.empty())
      throw fail(fmt::format("monomers {} and {} overlap by more than a radius (centres {:.3g} m apart)", near.front(), i,
                             (sample.position_m[i] - sample.position_m[static_cast<std::size_t>(near.front())]).norm()));
    hash.insert(static_cast<int>(i), sample.position_m[i]);
  }
  return sample;
}

}  // namespace dustagg
