#include "io/checkpoint.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <hdf5.h>
#include <stdexcept>

#include "io/atomic_output.hpp"
#include "io/hdf5_util.hpp"
#include "version.hpp"

namespace dustagg {
namespace {

void write_table(hid_t file, const char* name, const std::vector<double>& values, hsize_t columns) {
  const hsize_t dims[2] = {columns ? values.size() / columns : 0, columns};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t set = H5Dcreate2(file, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0 || (!values.empty() && H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0))
    throw std::runtime_error(fmt::format("cannot write checkpoint table {}", name));
  H5Dclose(set);
  H5Sclose(space);
}

std::vector<double> read_table(hid_t file, const char* name, hsize_t columns, hsize_t rows, const std::string& path) {
  const auto fail = [&](const char* why) { return std::runtime_error(fmt::format("checkpoint '{}': {} {}", path, name, why)); };
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0) throw fail("is missing");
  const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  hsize_t dims[2] = {0, 0};
  const bool shape_ok = H5Sget_simple_extent_ndims(space) == 2 && H5Sget_simple_extent_dims(space, dims, nullptr) == 2 &&
                        dims[1] == columns && dims[0] == rows;
  std::vector<double> values(rows * columns);
  const bool read_ok = shape_ok && (values.empty() || H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
  H5Sclose(space);
  H5Dclose(set);
  if (!shape_ok) throw fail("has the wrong shape");
  if (!read_ok) throw fail("cannot be read (corrupt or truncated)");
  return values;
}

void write_text(hid_t object, const char* name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, value.c_str());
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

std::string read_text(hid_t object, const char* name, const std::string& path) {
  if (H5Aexists(object, name) <= 0) throw std::runtime_error(fmt::format("checkpoint '{}': attribute {} is missing", path, name));
  const hid_t attr = H5Aopen(object, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attr);
  std::vector<char> buffer(H5Tget_size(type) + 1, '\0');
  const hid_t memory = H5Tcopy(H5T_C_S1);
  H5Tset_size(memory, buffer.size());
  H5Aread(attr, memory, buffer.data());
  H5Tclose(memory);
  H5Tclose(type);
  H5Aclose(attr);
  return buffer.data();
}

// 3: the run's initial energy and its maxima, for summaries of resumed runs; 4: the engine's storage order;
// 5: an energy ledger per particle group.
constexpr const char* checkpoint_format = "dustagg-checkpoint-5";
constexpr std::size_t ledger_columns = EnergyLedger::channel_count;

// One row per ledger, the channels in EnergyLedger::channels() order.
void write_ledgers(hid_t file, const char* name, const std::vector<EnergyLedger>& ledgers) {
  std::vector<double> values;
  for (const EnergyLedger& ledger : ledgers)
    for (const auto& [channel, value] : ledger.channels()) values.push_back(value);
  write_table(file, name, values, ledger_columns);
}

void put(std::vector<double>& out, const Vec3& v) { out.insert(out.end(), {v.x(), v.y(), v.z()}); }
Vec3 vec(const std::vector<double>& a, std::size_t row, std::size_t columns, std::size_t first) {
  return Vec3(a[row * columns + first], a[row * columns + first + 1], a[row * columns + first + 2]);
}

constexpr hsize_t particle_columns = 3 + 3 + 3 + 4 + 3 + 3;      // x v omega q f tau
constexpr hsize_t contact_columns = 2 + 3 + 3 + 1 + 3 + 1 + 1 + 3;  // i j, n1, n2, phi, normal, delta, F_d, springs
constexpr hsize_t wall_columns = 1 + 3 + 3 + 1 + 1 + 1 + 3;  // active, n1, anchor, phi, delta, F_d, springs

}  // namespace

void write_checkpoint(const std::string& path, const EngineState& s, const CheckpointInfo& info) {
  StagedFile staged(path, /*overwrite=*/true);
  {
    hdf5::report_errors_as_exceptions();
    const hid_t file = H5Fcreate(staged.staging().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) throw std::runtime_error(fmt::format("cannot create checkpoint '{}'", path));
    write_text(file, "format", checkpoint_format);
    write_text(file, "version", version_string);
    write_text(file, "step", std::to_string(s.step));
    write_text(file, "scene_path", info.scene_path);
    write_text(file, "scene_text", info.scene_text);
    std::string overrides;
    for (const std::string& o : info.overrides) overrides += o + "\n";
    write_text(file, "overrides", overrides);
    write_text(file, "backend", info.backend);
    write_text(file, "frames_written", std::to_string(info.frames_written));
    std::vector<double> particles;
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      put(particles, s.particles.position_m[p]);
      put(particles, s.particles.velocity_m_s[p]);
      put(particles, s.particles.angular_velocity_rad_s[p]);
      const Quat& q = s.particles.orientation[p];
      particles.insert(particles.end(), {q.w(), q.x(), q.y(), q.z()});
      put(particles, s.force_N[p]);
      put(particles, s.torque_Nm[p]);
    }
    write_table(file, "particles", particles, particle_columns);
    std::vector<double> contacts;
    for (const ContactRecord& c : s.contacts) {
      contacts.insert(contacts.end(), {static_cast<double>(c.i), static_cast<double>(c.j)});
      put(contacts, c.tangential.pointer_i_body);
      put(contacts, c.tangential.pointer_j_body);
      contacts.push_back(c.tangential.twist_rad);
      put(contacts, c.normal_old);
      contacts.insert(contacts.end(), {c.compression_m, c.damping_force_old_N, c.springs_old.rolling_J,
                                       c.springs_old.sliding_J, c.springs_old.twisting_J});
    }
    write_table(file, "contacts", contacts, contact_columns);
    std::vector<double> walls;
    for (const WallContact& w : s.wall_contacts) {
      walls.push_back(w.active);
      put(walls, w.pointer_body);
      put(walls, w.anchor_m);
      walls.insert(walls.end(), {w.twist_rad, w.compression_m, w.damping_force_old_N, w.springs_old.rolling_J,
                                 w.springs_old.sliding_J, w.springs_old.twisting_J});
    }
    write_table(file, "wall_contacts", walls, wall_columns);
    write_table(file, "storage_order", std::vector<double>(s.storage_order.begin(), s.storage_order.end()), 1);
    write_ledgers(file, "ledgers", s.ledgers);
    write_ledgers(file, "initial_ledgers", info.initial_energies);
    write_text(file, "max_contacts", std::to_string(info.max_contacts));
    write_text(file, "max_compression_m", fmt::format("{:.17g}", info.max_compression_m));
    if (H5Fclose(file) < 0) throw std::runtime_error(fmt::format("cannot write checkpoint '{}'", path));
  }
  staged.commit();
}

EngineState read_checkpoint(const std::string& path, CheckpointInfo& info) {
  const auto fail = [&](const std::string& why) { return std::runtime_error(fmt::format("checkpoint '{}': {}", path, why)); };
  if (!std::filesystem::exists(path)) throw fail("no such file");
  hdf5::report_errors_as_exceptions();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw fail("not an HDF5 file (or truncated)");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw fail("cannot be opened (corrupt?)");
  try {
    if (H5Aexists(file, "format") <= 0) throw fail("not a dustagg checkpoint");
    if (const std::string format = read_text(file, "format", path); format != checkpoint_format)
      throw fail(fmt::format("format '{}', this dustagg reads '{}': continue the run with the dustagg that started it, or start again",
                             format, checkpoint_format));
    EngineState s;
    s.step = std::stoll(read_text(file, "step", path));
    info.scene_path = read_text(file, "scene_path", path);
    info.scene_text = read_text(file, "scene_text", path);
    info.backend = read_text(file, "backend", path);
    info.frames_written = std::stoull(read_text(file, "frames_written", path));
    info.overrides.clear();
    const std::string overrides = read_text(file, "overrides", path);
    for (std::size_t from = 0, end; (end = overrides.find('\n', from)) != std::string::npos; from = end + 1)
      info.overrides.push_back(overrides.substr(from, end - from));
    const auto rows_of = [&](const char* name) {
      const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
      if (set < 0) throw fail(fmt::format("{} is missing", name));
      const hid_t space = H5Dget_space(set);
      hsize_t dims[2] = {0, 0};
      H5Sget_simple_extent_dims(space, dims, nullptr);
      H5Sclose(space);
      H5Dclose(set);
      return dims[0];
    };
    const hsize_t n = rows_of("particles"), m = rows_of("contacts");
    const std::vector<double> p = read_table(file, "particles", particle_columns, n, path);
    for (hsize_t k = 0; k < n; ++k) {
      s.particles.add(vec(p, k, particle_columns, 0), vec(p, k, particle_columns, 3), vec(p, k, particle_columns, 6));
      const std::size_t q = k * particle_columns + 9;
      s.particles.orientation.back() = Quat(p[q], p[q + 1], p[q + 2], p[q + 3]);
      s.force_N.push_back(vec(p, k, particle_columns, 13));
      s.torque_Nm.push_back(vec(p, k, particle_columns, 16));
      if (!s.particles.position_m.back().allFinite() || !s.particles.velocity_m_s.back().allFinite())
        throw fail(fmt::format("particle {} is not finite", k));
    }
    const std::vector<double> c = read_table(file, "contacts", contact_columns, m, path);
    for (hsize_t k = 0; k < m; ++k) {
      const double* row = &c[k * contact_columns];
      const int i = static_cast<int>(row[0]), j = static_cast<int>(row[1]);
      if (!(i >= 0 && i < j && static_cast<hsize_t>(j) < n)) throw fail(fmt::format("contact {} has invalid particles", k));
      s.contacts.push_back({i, j, {vec(c, k, contact_columns, 2), vec(c, k, contact_columns, 5), row[8]},
                            vec(c, k, contact_columns, 9), row[12], row[13], {row[14], row[15], row[16]}});
    }
    const hsize_t wall_rows = rows_of("wall_contacts");
    if (n > 0 ? wall_rows % n != 0 : wall_rows != 0) throw fail("wall_contacts does not match the particles");
    const std::vector<double> w = read_table(file, "wall_contacts", wall_columns, wall_rows, path);
    for (hsize_t k = 0; k < wall_rows; ++k) {
      const double* row = &w[k * wall_columns];
      WallContact wc;
      wc.active = row[0] != 0.0;
      wc.pointer_body = vec(w, k, wall_columns, 1);
      wc.anchor_m = vec(w, k, wall_columns, 4);
      wc.twist_rad = row[7], wc.compression_m = row[8], wc.damping_force_old_N = row[9];
      wc.springs_old = {row[10], row[11], row[12]};
      s.wall_contacts.push_back(wc);
    }
    const auto read_ledgers = [&](const char* name) {
      const hsize_t rows = rows_of(name);
      if (rows == 0) throw fail(fmt::format("{} holds no energy ledger", name));
      const std::vector<double> values = read_table(file, name, ledger_columns, rows, path);
      std::vector<EnergyLedger> ledgers(rows);
      for (hsize_t g = 0; g < rows; ++g) {
        std::size_t k = g * ledger_columns;
        EnergyLedger::for_each_channel([&](const char*, double& channel) { channel = values[k++]; }, ledgers[g]);
      }
      return ledgers;
    };
    const hsize_t ordered = rows_of("storage_order");
    if (ordered != 0 && ordered != n) throw fail("storage_order does not match the particles");
    for (const double index : read_table(file, "storage_order", 1, ordered, path)) {
      if (!(index >= 0.0 && index < static_cast<double>(n))) throw fail("storage_order names a particle that is not there");
      s.storage_order.push_back(static_cast<std::int64_t>(index));
    }
    s.ledgers = read_ledgers("ledgers");
    info.initial_energies = read_ledgers("initial_ledgers");
    if (info.initial_energies.size() != s.ledgers.size()) throw fail("initial_ledgers and ledgers have different numbers of groups");
    info.max_contacts = std::stoull(read_text(file, "max_contacts", path));
    info.max_compression_m = std::stod(read_text(file, "max_compression_m", path));
    H5Fclose(file);
    return s;
  } catch (...) {
    H5Fclose(file);
    throw;
  }
}

}  // namespace dustagg
