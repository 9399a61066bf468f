#include "cosserat/errors.h"

#include <cstdio>

#include "common/key_schema.h"

namespace gouge::cosserat {

namespace {
std::string SolverMessage(int step, double strain, double dgamma, const std::string& reason) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "cosserat: load step %d stopped at strain %.6g (step size %.3g): ", step,
                strain, dgamma);
  return buf + reason;
}
}  // namespace

SolverError::SolverError(int step, double strain, double dgamma, const std::string& reason)
    : std::runtime_error(SolverMessage(step, strain, dgamma, reason)), step_(step), strain_(strain) {}

void CheckPetsc(PetscErrorCode ierr, const char* what) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw PetscFailure(std::string("cosserat: PETSc error while ") + what + ": " +
                     (text ? text : "unknown error") + " (code " + std::to_string(ierr) + ")");
}

void ThrowInput(const std::string& source, const std::string& key, const std::string& value,
                const std::string& allowed) {
  throw gouge::InputError(source, key, value, allowed);
}

std::string FormatValue(double v) { return NumberText(v); }

}  // namespace gouge::cosserat
