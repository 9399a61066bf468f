// A self-contained picture of the DEM state at one instant: what homogenize/ consumes.
// Plain data, SI units. dem/ fills it on sampling steps; homogenize/ never calls back into the engine.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace gouge::dem {

/// Who the partner of a contact is: plate contacts carry the plate they touch, which homogenization
/// needs (docs/theory/homogenization.md, "Setting and conventions").
enum class PartnerKind : std::int8_t { kParticle = 0, kBottomPlate = 1, kTopPlate = 2 };

/// Particles, structure of arrays, one column per grain.
struct ParticleSnapshot {
  std::vector<std::int64_t> id;   ///< stable grain id
  Eigen::Matrix3Xd x;             ///< position, m (x and z wrapped into the periodic box)
  Eigen::Matrix3Xd v;             ///< velocity, m/s
  Eigen::Matrix3Xd w;             ///< angular velocity, rad/s
  Eigen::Matrix3Xd theta;         ///< accumulated rotation vector (integral of w dt), rad
  Eigen::Matrix3Xd unwrapped_x;   ///< position without periodic wrapping, m
  std::vector<double> radius;     ///< m
  std::vector<double> mass;       ///< kg
  std::vector<double> inertia;    ///< moment of inertia 2/5 m r^2, kg m^2
  std::size_t size() const { return radius.size(); }
};

/// Contacts, structure of arrays, one column per contact. Each particle-particle contact is listed once.
struct ContactSnapshot {
  std::vector<std::int32_t> p;       ///< index (into ParticleSnapshot) of the flowing particle
  std::vector<std::int32_t> q;       ///< index of the partner particle, -1 for a plate
  std::vector<PartnerKind> partner;  ///< particle or which plate
  Eigen::Matrix3Xd force;            ///< total contact force on p (normal + tangential), N
  Eigen::Matrix3Xd moment;           ///< contact moment on p (rolling resistance only, no lever arm), N m
  Eigen::Matrix3Xd point;            ///< contact point, m (x, z in the frame of p's wrapped position)
  Eigen::Matrix3Xd branch;           ///< segment L: x_q - x_p (minimum image) or x_c - x_p for a plate, m
  std::vector<double> normal_force;  ///< magnitude of the normal force, N
  std::vector<std::uint8_t> sliding;        ///< 1 if the tangential spring sits at the Coulomb cap
  std::vector<std::uint8_t> rolling_at_cap; ///< 1 if the rolling spring sits at its plastic cap
  std::size_t size() const { return p.size(); }
};

/// One sampled instant of a run.
struct Snapshot {
  std::int64_t step = 0;
  int index = -1;               ///< its place in the run's sequence (snapshots/NNNNNN.h5), -1 if not recorded
  std::uint64_t run_id = 0;     ///< the run that wrote it (dem/run_identity.h), 0 if not recorded
  std::uint64_t scene_hash = 0; ///< hash of the run's resolved scene (HashText), 0 if not recorded
  double time = 0.0;       ///< s
  int stage = 0;           ///< index of the stage in the scene
  double strain = 0.0;     ///< cumulative shear strain
  double lx = 0.0;         ///< periodic length in x, m
  double lz = 0.0;         ///< periodic length in z, m
  double y_bottom = 0.0;   ///< mean surface height of the bottom plate, m
  double y_top = 0.0;      ///< mean surface height of the top plate, m
  Eigen::Vector3d bottom_plate_velocity = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Vector3d top_plate_velocity = Eigen::Vector3d::Zero();     ///< m/s
  Eigen::Vector3d bottom_plate_force = Eigen::Vector3d::Zero();  ///< force the grains exert on it, N
  Eigen::Vector3d top_plate_force = Eigen::Vector3d::Zero();     ///< force the grains exert on it, N
  ParticleSnapshot particles;
  ContactSnapshot contacts;
  double area() const { return lx * lz; }
};

}  // namespace gouge::dem
