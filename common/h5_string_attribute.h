// String attributes of gouge's HDF5 files (run.h5, snapshots, the /profiles group): units, the scene,
// kernels, layouts. Written as scalar variable-length UTF-8 strings, the type h5py reads as str (a
// fixed-length ASCII string reads as bytes); read back whether variable- or fixed-length, so that files
// written with fixed-length strings stay readable.
#pragma once

#include <hdf5.h>

#include <string>

namespace gouge {

/// Attaches `name` = `value` to the HDF5 object `obj` (file, group or dataset). Returns false if an
/// HDF5 call failed (the caller names the file).
bool WriteStringAttribute(hid_t obj, const char* name, const std::string& value);

/// Reads the string attribute `name` of `obj` into `value`. Returns false if it is missing, not a
/// string, or an HDF5 call failed.
bool ReadStringAttribute(hid_t obj, const char* name, std::string& value);

}  // namespace gouge
