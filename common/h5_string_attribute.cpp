#include "common/h5_string_attribute.h"

#include <cstring>
#include <vector>

namespace gouge {

namespace {

// Closes an HDF5 id on scope exit (ids < 0 are failed calls and are not closed).
struct Id {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Id() {
    if (id >= 0) close(id);
  }
};

// A variable-length string type (C strings in memory) of character set `cset`.
hid_t NewVariableStringType(H5T_cset_t cset) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  if (type < 0) return type;
  if (H5Tset_size(type, H5T_VARIABLE) < 0 || H5Tset_cset(type, cset) < 0) {
    H5Tclose(type);
    return -1;
  }
  return type;
}

}  // namespace

bool WriteStringAttribute(hid_t obj, const char* name, const std::string& value) {
  const Id type{NewVariableStringType(H5T_CSET_UTF8), H5Tclose};
  const Id space{H5Screate(H5S_SCALAR), H5Sclose};
  if (type.id < 0 || space.id < 0) return false;
  const Id attr{H5Acreate2(obj, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attr.id < 0) return false;
  const char* text = value.c_str();
  return H5Awrite(attr.id, type.id, &text) >= 0;
}

bool ReadStringAttribute(hid_t obj, const char* name, std::string& value) {
  if (H5Aexists(obj, name) <= 0) return false;
  const Id attr{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  if (attr.id < 0) return false;
  const Id stored{H5Aget_type(attr.id), H5Tclose};
  if (stored.id < 0 || H5Tget_class(stored.id) != H5T_STRING) return false;
  const htri_t variable = H5Tis_variable_str(stored.id);
  if (variable < 0) return false;
  if (variable > 0) {
    const Id mem{NewVariableStringType(H5Tget_cset(stored.id)), H5Tclose};
    const Id space{H5Aget_space(attr.id), H5Sclose};
    if (mem.id < 0 || space.id < 0 || H5Sget_simple_extent_npoints(space.id) != 1) return false;
    char* text = nullptr;
    if (H5Aread(attr.id, mem.id, &text) < 0) return false;
    value = text != nullptr ? text : "";
    H5free_memory(text);
    return true;
  }
  // fixed length: one byte more than stored, so that the conversion keeps the last character and adds
  // the terminating null
  std::vector<char> buffer(H5Tget_size(stored.id) + 1, '\0');
  const Id mem{H5Tcopy(H5T_C_S1), H5Tclose};
  if (mem.id < 0 || H5Tset_size(mem.id, buffer.size()) < 0 || H5Tset_strpad(mem.id, H5T_STR_NULLTERM) < 0) return false;
  if (H5Aread(attr.id, mem.id, buffer.data()) < 0) return false;
  value.assign(buffer.data(), std::strlen(buffer.data()));
  return true;
}

}  // namespace gouge
