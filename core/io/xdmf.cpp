#include "io/xdmf.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/os.h>
#include <stdexcept>
#include <vector>

#include "io/hdf5_util.hpp"
#include "io/sample_io.hpp"

namespace dustagg {

namespace {

using hdf5::Handle;

struct Trajectory {
  hsize_t frames = 0, particles = 0;
  std::vector<double> times_s;
};

Trajectory read_extent(hid_t file, const std::string& path) {
  Handle set{H5Dopen2(file, "particles/all/position/value", H5P_DEFAULT), H5Dclose};
  if (set.id < 0) throw std::runtime_error(fmt::format("'{}' has no particles/all/position", path));
  Handle space{H5Dget_space(set.id), H5Sclose};
  std::array<hsize_t, 3> dims{};
  if (H5Sget_simple_extent_ndims(space.id) != 3 || H5Sget_simple_extent_dims(space.id, dims.data(), nullptr) < 0 || dims[2] != 3)
    throw std::runtime_error(fmt::format("'{}': particles/all/position/value is not [frames, particles, 3]", path));
  Trajectory t{dims[0], dims[1], std::vector<double>(dims[0])};
  Handle times{H5Dopen2(file, "particles/all/position/time", H5P_DEFAULT), H5Dclose};
  if (times.id < 0 || H5Dread(times.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t.times_s.data()) < 0)
    throw std::runtime_error(fmt::format("'{}': cannot read particles/all/position/time", path));
  return t;
}

// Objects carry no creation times, so the same run writes the same bytes (reproducible files).
Handle untimed(hid_t class_id) {
  Handle props{H5Pcreate(class_id), H5Pclose};
  H5Pset_obj_track_times(props.id, false);
  return props;
}

void check(herr_t status, const std::string& path, const char* what) {
  if (status < 0) throw std::runtime_error(fmt::format("'{}': cannot write {}", path, what));
}

template <class T>
void write_dataset(hid_t group, const char* name, hid_t type, const std::vector<hsize_t>& dims, const std::vector<T>& values,
                   const std::string& path) {
  Handle space{H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
  const Handle props = untimed(H5P_DATASET_CREATE);
  Handle set{H5Dcreate2(group, name, type, space.id, H5P_DEFAULT, props.id, H5P_DEFAULT), H5Dclose};
  check(set.id < 0 ? -1 : H5Dwrite(set.id, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), path, name);
}

// Frame `frame` of the time series `source` ([frames, n, 3] values) as a virtual [n, 3] dataset.
void write_frame_view(hid_t group, const char* name, const char* source, const Trajectory& t, hsize_t frame, const std::string& path) {
  const std::vector<hsize_t> source_dims{t.frames, t.particles, 3}, view_dims{t.particles, 3};
  Handle source_space{H5Screate_simple(3, source_dims.data(), nullptr), H5Sclose};
  const std::array<hsize_t, 3> start{frame, 0, 0}, count{1, t.particles, 3};
  check(H5Sselect_hyperslab(source_space.id, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), path, name);
  Handle view_space{H5Screate_simple(2, view_dims.data(), nullptr), H5Sclose};
  const Handle props = untimed(H5P_DATASET_CREATE);
  check(H5Pset_virtual(props.id, view_space.id, ".", source, source_space.id), path, name);  // ".": this file
  Handle set{H5Dcreate2(group, name, H5T_IEEE_F64LE, view_space.id, H5P_DEFAULT, props.id, H5P_DEFAULT), H5Dclose};
  check(set.id, path, name);
}

void write_views(hid_t file, const Trajectory& t, double radius_m, const std::string& path) {
  if (H5Lexists(file, "xdmf", H5P_DEFAULT) > 0) check(H5Ldelete(file, "xdmf", H5P_DEFAULT), path, "xdmf");
  const Handle group_props = untimed(H5P_GROUP_CREATE);
  Handle views{H5Gcreate2(file, "xdmf", H5P_DEFAULT, group_props.id, H5P_DEFAULT), H5Gclose};
  check(views.id, path, "xdmf");
  std::vector<long long> vertices(t.particles);
  for (hsize_t p = 0; p < t.particles; ++p) vertices[p] = static_cast<long long>(p);
  write_dataset(views.id, "vertices", H5T_NATIVE_LLONG, {t.particles, 1}, vertices, path);
  write_dataset(views.id, "radius", H5T_NATIVE_DOUBLE, {t.particles}, std::vector<double>(t.particles, radius_m), path);
  for (hsize_t f = 0; f < t.frames; ++f) {
    const std::string name = fmt::format("frame{}", f);
    Handle frame{H5Gcreate2(views.id, name.c_str(), H5P_DEFAULT, group_props.id, H5P_DEFAULT), H5Gclose};
    check(frame.id, path, "xdmf frame");
    write_frame_view(frame.id, "position", "/particles/all/position/value", t, f, path);
    write_frame_view(frame.id, "velocity", "/particles/all/velocity/value", t, f, path);
  }
}

// The four corners of a wall's quadrilateral over the box [lo, hi]: the box's corners projected onto the
// wall's plane give its extent along two in-plane axes; a side wall ends at its top.
std::array<Vec3, 4> wall_corners(const Wall& w, const Vec3& lo, const Vec3& hi) {
  const Vec3 n = w.normal.normalized();
  const Vec3 helper = std::fabs(n.y()) < 0.9 ? Vec3::UnitY() : Vec3::UnitX();
  const Vec3 u = n.cross(helper).normalized(), v = n.cross(u);
  double u_lo = 1e300, u_hi = -1e300, v_lo = 1e300, v_hi = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 c((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(), (corner & 4) ? hi.z() : lo.z());
    const Vec3 d = c - w.point_m;
    u_lo = std::min(u_lo, d.dot(u)), u_hi = std::max(u_hi, d.dot(u));
    v_lo = std::min(v_lo, d.dot(v)), v_hi = std::max(v_hi, d.dot(v));
  }
  std::array<Vec3, 4> out{w.point_m + u_lo * u + v_lo * v, w.point_m + u_hi * u + v_lo * v, w.point_m + u_hi * u + v_hi * v,
                          w.point_m + u_lo * u + v_hi * v};
  for (Vec3& c : out) c.y() = std::min(c.y(), w.top_y_m);
  return out;
}

}  // namespace

void write_walls_xdmf(const std::string& h5_path, const std::string& xdmf_path, const std::vector<Wall>& walls) {
  const Sample first = read_sample(h5_path, 0);
  const double margin_m = 2.0 * first.radius_m.value_or(0.0);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& x : first.position_m) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  lo.array() -= margin_m, hi.array() += margin_m;
  {
    Handle file{H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw std::runtime_error(fmt::format("'{}': cannot be opened for writing", h5_path));
    std::vector<double> corners;
    std::vector<long long> quads;
    for (const Wall& w : walls)
      for (const Vec3& c : wall_corners(w, lo, hi)) {
        quads.push_back(static_cast<long long>(corners.size() / 3));
        corners.insert(corners.end(), {c.x(), c.y(), c.z()});
      }
    Handle views{H5Gopen2(file.id, "xdmf", H5P_DEFAULT), H5Gclose};
    check(views.id, h5_path, "xdmf (write the particles' sidecar first)");
    write_dataset(views.id, "wall_corners", H5T_NATIVE_DOUBLE, {4 * walls.size(), 3}, corners, h5_path);
    write_dataset(views.id, "wall_quads", H5T_NATIVE_LLONG, {walls.size(), 4}, quads, h5_path);
  }
  const std::string h5 = std::filesystem::path(h5_path).filename().string();
  auto out = fmt::output_file(xdmf_path);
  out.print("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n  <Grid Name=\"walls\" GridType=\"Uniform\">\n");
  out.print("   <Topology TopologyType=\"Quadrilateral\" NumberOfElements=\"{0}\">\n    <DataItem Dimensions=\"{0} 4\" "
            "NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">{1}:/xdmf/wall_quads</DataItem>\n   </Topology>\n",
            walls.size(), h5);
  out.print("   <Geometry GeometryType=\"XYZ\">\n    <DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" "
            "Format=\"HDF\">{}:/xdmf/wall_corners</DataItem>\n   </Geometry>\n",
            4 * walls.size(), h5);
  out.print("  </Grid>\n </Domain>\n</Xdmf>\n");
}

void write_xdmf(const std::string& h5_path, const std::string& xdmf_path) {
  hdf5::report_errors_as_exceptions();
  Trajectory t;
  {
    Handle file{H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw std::runtime_error(fmt::format("'{}': cannot be opened for writing", h5_path));
    t = read_extent(file.id, h5_path);
    Handle parameters{H5Gopen2(file.id, "parameters", H5P_DEFAULT), H5Gclose};
    const std::optional<double> radius_m = parameters.id < 0 ? std::nullopt : hdf5::number_attribute(parameters.id, "radius_m");
    if (!radius_m) throw std::runtime_error(fmt::format("'{}' has no parameters/radius_m", h5_path));
    write_views(file.id, t, *radius_m, h5_path);
  }
  const std::string h5 = std::filesystem::path(h5_path).filename().string();
  auto out = fmt::output_file(xdmf_path);
  out.print("<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n");
  out.print("  <Grid Name=\"trajectory\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  const auto item = [&](const std::string& dims, const char* number_type, int precision, const std::string& dataset) {
    return fmt::format("<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:{}</DataItem>", dims,
                       number_type, precision, h5, dataset);
  };
  const std::size_t n = t.particles;
  for (hsize_t f = 0; f < t.frames; ++f) {
    const std::string frame = fmt::format("/xdmf/frame{}", f), vectors = fmt::format("{} 3", n);
    out.print("   <Grid Name=\"frame{}\" GridType=\"Uniform\">\n    <Time Value=\"{:.17g}\"/>\n", f, t.times_s[f]);
    out.print("    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\">\n     {}\n    </Topology>\n", n,
              item(fmt::format("{} 1", n), "Int", 8, "/xdmf/vertices"));
    out.print("    <Geometry GeometryType=\"XYZ\">\n     {}\n    </Geometry>\n", item(vectors, "Float", 8, frame + "/position"));
    // Positions once more as a field: time-series readers (meshio) take only fields, not geometry, per frame.
    for (const char* field : {"position", "velocity"})
      out.print("    <Attribute Name=\"{}\" AttributeType=\"Vector\" Center=\"Node\">\n     {}\n    </Attribute>\n", field,
                item(vectors, "Float", 8, frame + "/" + field));
    out.print("    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n     {}\n    </Attribute>\n",
              item(std::to_string(n), "Float", 8, "/xdmf/radius"));
    out.print("   </Grid>\n");
  }
  out.print("  </Grid>\n </Domain>\n</Xdmf>\n");
}

}  // namespace dustagg
