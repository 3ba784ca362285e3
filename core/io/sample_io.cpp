#include "io/sample_io.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <hdf5.h>
#include <stdexcept>
#include <vector>

#include "io/h5md_writer.hpp"
#include "io/hdf5_util.hpp"
#include "version.hpp"

namespace dustagg {

void write_sample(const std::string& path, const Sample& sample, const Material& mat) {
  RunParameters params;
  params.text = {{"command", "generate"}, {"kind", sample.kind}, {"seed", std::to_string(sample.seed)},
                 {"material", mat.name}, {"version", version_string}, {"units", "SI"}};
  params.numbers = sample.parameters;
  params.numbers.emplace_back("radius_m", mat.radius_m);
  if (sample.floor_y_m) params.numbers.emplace_back("floor_y_m", *sample.floor_y_m);
  H5mdWriter writer(path, sample.position_m.size(), params);
  Particles particles;
  for (const Vec3& p : sample.position_m) particles.add(p, Vec3::Zero());
  writer.write_frame(0, 0.0, particles, EnergyLedger{});
  writer.close();
}

using hdf5::Handle;
using hdf5::number_attribute;
using hdf5::string_attribute;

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

  std::vector<double> buffer(dims[1] * 3);
  const hsize_t start[3] = {static_cast<hsize_t>(wanted), 0, 0}, count[3] = {1, dims[1], 3};
  H5Sselect_hyperslab(space.id, H5S_SELECT_SET, start, nullptr, count, nullptr);
  Handle memory{H5Screate_simple(3, count, nullptr), H5Sclose};
  if (H5Dread(dataset.id, H5T_NATIVE_DOUBLE, memory.id, space.id, H5P_DEFAULT, buffer.data()) < 0)
    throw fail("positions cannot be read (corrupt or truncated)");

  Sample sample;
  sample.kind = "loaded";
  for (hsize_t i = 0; i < dims[1]; ++i) {
    const Vec3 p(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]);
    if (!p.allFinite()) throw fail(fmt::format("particle {} has a non-finite position", i));
    sample.position_m.push_back(p);
  }
  if (H5Lexists(file.id, "parameters", H5P_DEFAULT) > 0) {
    Handle params{H5Gopen2(file.id, "parameters", H5P_DEFAULT), H5Gclose};
    if (auto kind = string_attribute(params.id, "kind")) sample.kind = *kind;
    if (auto seed = string_attribute(params.id, "seed")) sample.seed = std::stoull(*seed);
    sample.floor_y_m = number_attribute(params.id, "floor_y_m");
  }
  return sample;
}

}  // namespace dustagg
