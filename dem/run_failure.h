// A run that started and then could not go on because the scene's numbers do not hold up in time: its
// state turned non-finite, a grain left the gap between the plates, or the grains spread so far that
// the neighbour grid outgrew memory. The time step, stiffness or servo of the scene are at fault, as
// for bad input, so `gouge run` leaves with exit code 2 (apps/main.cpp); the run folder keeps what was
// written, with restart/failed.restart holding the last good state where there is one.
#pragma once

#include <stdexcept>

namespace gouge::dem {

class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace gouge::dem
