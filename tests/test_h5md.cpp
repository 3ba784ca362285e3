// The H5MD writer: the layout of H5MD 1.1 and the values written, read back with the HDF5 C API.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "io/h5md_writer.hpp"

namespace dustagg {
namespace {

std::vector<hsize_t> dims_of(hid_t file, const char* path) {
  const hid_t dataset = H5Dopen2(file, path, H5P_DEFAULT);
  EXPECT_GE(dataset, 0) << path;
  const hid_t space = H5Dget_space(dataset);
  std::vector<hsize_t> dims(H5Sget_simple_extent_ndims(space));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(dataset);
  return dims;
}

std::vector<double> read_doubles(hid_t file, const char* path) {
  std::vector<hsize_t> dims = dims_of(file, path);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<double> out(n);
  const hid_t dataset = H5Dopen2(file, path, H5P_DEFAULT);
  H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data());
  H5Dclose(dataset);
  return out;
}

TEST(H5md, LayoutAndValuesRoundTrip) {
  const auto path = std::filesystem::temp_directory_path() / "dustagg_test_trajectory.h5";
  std::filesystem::remove(path);
  Particles p;
  p.add(Vec3(1, 2, 3), Vec3(4, 5, 6), Vec3(7, 8, 9));
  p.add(Vec3(-1, -2, -3), Vec3(0, 0, 0));
  {
    H5mdWriter writer(path.string(), 2, {{{"damping", "viscoelastic"}}, {{"dt_s", 1.5e-10}}, {{"steps", 20}}});
    for (int frame = 0; frame < 3; ++frame) {
      EnergyLedger e;
      e.kinetic_translational_J = frame;
      writer.write_frame(10 * frame, 1e-9 * frame, p, e);
      p.position_m[0].x() += 1.0;
    }
  }
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  // H5MD version attribute
  const hid_t h5md = H5Gopen2(file, "h5md", H5P_DEFAULT);
  int version[2] = {0, 0};
  const hid_t attr = H5Aopen(h5md, "version", H5P_DEFAULT);
  H5Aread(attr, H5T_NATIVE_INT, version);
  H5Aclose(attr);
  H5Gclose(h5md);
  EXPECT_EQ(version[0], 1);
  EXPECT_EQ(version[1], 1);

  EXPECT_EQ(dims_of(file, "particles/all/position/value"), (std::vector<hsize_t>{3, 2, 3}));
  EXPECT_EQ(dims_of(file, "particles/all/orientation/value"), (std::vector<hsize_t>{3, 2, 4}));
  const std::vector<double> x = read_doubles(file, "particles/all/position/value");
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[6], 2.0);   // frame 1, particle 0, x
  EXPECT_EQ(x[12], 3.0);  // frame 2
  EXPECT_EQ(x[5], -3.0);
  EXPECT_EQ(read_doubles(file, "particles/all/position/time"), (std::vector<double>{0.0, 1e-9, 2e-9}));
  EXPECT_EQ(read_doubles(file, "particles/all/angular_velocity/value")[2], 9.0);
  EXPECT_EQ(read_doubles(file, "observables/energy/kinetic_translational/value"), (std::vector<double>{0, 1, 2}));
  EXPECT_GT(H5Aexists_by_name(file, "parameters", "damping", H5P_DEFAULT), 0);
  EXPECT_GT(H5Aexists_by_name(file, "parameters", "dt_s", H5P_DEFAULT), 0);
  H5Fclose(file);
  std::filesystem::remove(path);
}

TEST(H5md, RefusesToOverwriteAnExistingFile) {
  const auto path = std::filesystem::temp_directory_path() / "dustagg_test_exists.h5";
  { std::ofstream(path) << "x"; }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the refusal is expected: keep HDF5's own trace quiet
  EXPECT_THROW(H5mdWriter(path.string(), 1, {}), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace dustagg
