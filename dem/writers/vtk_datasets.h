// The VTK data sets of one snapshot: grains (vtkUnstructuredGrid of vertices), contacts (one line per
// contact) and the two plates (quads), with the arrays ParaView colours by. Used by the run's VTK
// writer and, through the files it writes, by `gouge render` and scripts/paraview/gouge_open.py.
#pragma once

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include <string>
#include <vector>

#include "dem/plates.h"
#include "dem/snapshot.h"

namespace gouge::dem {

/// Names of the per-grain arrays of particles_NNNNNN.vtu (point data).
namespace vtk_fields {
inline constexpr const char* kRadius = "radius";                      ///< m
inline constexpr const char* kId = "id";                              ///< stable grain id
inline constexpr const char* kSizeClass = "size_class";               ///< index into particles.radii
inline constexpr const char* kVelocity = "velocity";                  ///< m/s
inline constexpr const char* kAngularVelocity = "angular_velocity";   ///< rad/s
inline constexpr const char* kRotation = "rotation";                  ///< accumulated rotation vector, rad
inline constexpr const char* kContacts = "contacts";                  ///< number of contacts (plates included)
inline constexpr const char* kRollingFraction = "rolling_cap_fraction";  ///< of its contacts at the rolling cap
inline constexpr const char* kSlidingFraction = "sliding_fraction";      ///< of its contacts at the Coulomb cap
// contacts_NNNNNN.vtp (cell data, one line per contact)
inline constexpr const char* kNormalForce = "normal_force";          ///< magnitude, N
inline constexpr const char* kTangentialForce = "tangential_force";  ///< vector on the first grain, N
inline constexpr const char* kRollingMoment = "rolling_moment";      ///< vector on the first grain, N m
inline constexpr const char* kRollingAtCap = "rolling_at_cap";       ///< 1 if the rolling spring is at its cap
inline constexpr const char* kSliding = "sliding";                   ///< 1 if the tangential spring is at its cap
inline constexpr const char* kPartner = "partner";                   ///< 0 grain, 1 bottom plate, 2 top plate
// plates_NNNNNN.vtp (cell data)
inline constexpr const char* kPlate = "plate";                       ///< 0 bottom, 1 top
inline constexpr const char* kPlateForce = "force";                  ///< force of the grains on the plate, N
inline constexpr const char* kPlateVelocity = "velocity";            ///< m/s
}  // namespace vtk_fields

/// One plate as drawn: its surface profile and where it stands.
struct PlateView {
  const PlateSurface* surface = nullptr;
  PlateState state;
};

/// Grains as vertices with their arrays; size classes from the scene's radii (nearest radius).
vtkSmartPointer<vtkUnstructuredGrid> ParticlesDataSet(const Snapshot& s, const std::vector<double>& class_radii);
/// One line per contact from the first grain's centre to the partner's nearest periodic image (or to
/// the contact point on a plate), so that no line spans the box.
vtkSmartPointer<vtkPolyData> ContactsDataSet(const Snapshot& s);
/// Both plates over the box, x in [0, lx] and z in [0, lz], sawtooth profile at its current shift.
vtkSmartPointer<vtkPolyData> PlatesDataSet(const PlateView& bottom, const PlateView& top, double lx, double lz);

/// Writes a data set as VTK XML, zlib-compressed, its arrays laid out as `mode` says, atomically
/// (path.tmp, then rename).
void WriteVtkXml(vtkDataObject* data, const std::string& path, VtkDataMode mode = VtkDataMode::kBinary);

}  // namespace gouge::dem
