// Files `gouge cosserat` writes into the output folder, each atomically (temporary name, then rename):
// response.csv, profile_<k>.csv (nodes) and profile_gp_<k>.csv (integration points), band.csv,
// cosserat.h5, profiles_<k>.vtr with profiles.pvd. Rank 0 writes; values are checked finite first.
#pragma once

#include <string>
#include <vector>

#include "cosserat/run.h"

namespace gouge::cosserat {

/// Writes `content` to `path` through `path`.tmp and a rename.
void WriteFileAtomic(const std::string& path, const std::string& content);
/// response.csv: one row per committed step.
std::string ResponseCsv(const std::vector<StepRecord>& steps);
/// Nodal profile CSV (y, u_x, u_y, omega_z, v_x/V, Omega_z, omega_z - Omega_z).
std::string NodalProfileCsv(const Profile& p);
/// Integration-point profile CSV (plastic strain and rate, stresses, couple stresses, dissipation).
std::string PointProfileCsv(const Profile& p);
/// band.csv: one row per profile.
std::string BandCsv(const std::vector<ProfileRecord>& profiles);
/// Throws SolverError if any profile value is not finite.
void CheckFinite(const ProfileRecord& rec);
/// cosserat.h5: /response/<column>, /profiles/<k>/<field>, attributes with strain and band values.
void WriteHdf5(const std::string& path, const std::vector<StepRecord>& steps,
               const std::vector<ProfileRecord>& profiles);
/// profiles_<k>.vtr (rectilinear grid along y, binary, zlib-compressed).
void WriteVtr(const std::string& path, const Profile& p);
/// profiles.pvd: a collection of the .vtr files with their strains as timesteps.
void WritePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& files);

}  // namespace gouge::cosserat
