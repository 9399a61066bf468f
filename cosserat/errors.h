// Errors leaving cosserat/: input errors as gouge::InputError, PETSc error codes
// turned into exceptions at the public boundary, and a solver failure that names where and why.
#pragma once

#include <petscsys.h>

#include <stdexcept>
#include <string>

#include "common/input_error.h"

namespace gouge::cosserat {

/// A PETSc call failed; what() carries PETSc's message and what the layer was doing.
class PetscFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The load stepping could not continue: names the step, the strain, the step size and the reason.
class SolverError : public std::runtime_error {
 public:
  /// step: load step number; strain: last converged strain U/H0; dgamma: the step size that failed.
  SolverError(int step, double strain, double dgamma, const std::string& reason);
  int step() const { return step_; }
  double strain() const { return strain_; }

 private:
  int step_;
  double strain_;
};

/// Throws PetscFailure when ierr is non-zero; `what` says what the layer was doing.
void CheckPetsc(PetscErrorCode ierr, const char* what);

/// Throws gouge::InputError(source, key, value, allowed).
[[noreturn]] void ThrowInput(const std::string& source, const std::string& key, const std::string& value,
                             const std::string& allowed);

/// A double as the user would write it: gouge::NumberText, the shortest form that reads back the same.
std::string FormatValue(double v);

}  // namespace gouge::cosserat
