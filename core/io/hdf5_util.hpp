// Small helpers for reading HDF5 files with the C API: identifiers closed at the end of their scope, and
// optional scalar attributes.
#pragma once

#include <cstdint>
#include <hdf5.h>
#include <optional>
#include <string>
#include <vector>

namespace dustagg::hdf5 {

// Closes an HDF5 identifier when it goes out of scope.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t id_, herr_t (*close_)(hid_t)) : id(id_), close(close_) {}
  Handle(Handle&& other) noexcept : id(other.id), close(other.close) { other.id = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id >= 0) close(id);
  }
};

// dustagg reports HDF5 failures as exceptions naming the file: HDF5's own error stack (many lines
// about internal calls) is not printed.
inline void report_errors_as_exceptions() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

inline std::optional<std::string> string_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return std::nullopt;
  Handle attr{H5Aopen(object, name, H5P_DEFAULT), H5Aclose};
  Handle type{H5Aget_type(attr.id), H5Tclose};
  if (H5Tget_class(type.id) != H5T_STRING) return std::nullopt;
  std::vector<char> buffer(H5Tget_size(type.id) + 1, '\0');
  Handle memory{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(memory.id, buffer.size());
  if (H5Aread(attr.id, memory.id, buffer.data()) < 0) return std::nullopt;
  return std::string(buffer.data());
}

inline std::optional<double> number_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return std::nullopt;
  Handle attr{H5Aopen(object, name, H5P_DEFAULT), H5Aclose};
  double value = 0.0;
  if (H5Aread(attr.id, H5T_NATIVE_DOUBLE, &value) < 0) return std::nullopt;
  return value;
}

// A whole-number attribute; older files wrote some (seeds) as text, which is read too.
inline std::optional<std::int64_t> integer_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) return std::nullopt;
  if (const std::optional<std::string> text = string_attribute(object, name)) return std::stoll(*text);
  Handle attr{H5Aopen(object, name, H5P_DEFAULT), H5Aclose};
  long long value = 0;
  if (H5Aread(attr.id, H5T_NATIVE_LLONG, &value) < 0) return std::nullopt;
  return value;
}

}  // namespace dustagg::hdf5
