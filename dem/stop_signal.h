// SIGINT / SIGTERM as a request to stop at a safe point: inside a StopSignalScope the handler only
// records the signal, and the work that polls StopSignal() ends itself cleanly (a run writes its
// restart file; a study stops its homogenization child and takes no more runs).
#pragma once

namespace gouge::dem {

/// While one is alive, SIGINT and SIGTERM are recorded rather than ending the process. Scopes nest:
/// the outermost one clears the record and installs the handler, the inner ones keep what the outer
/// one recorded (a study's scope around its runs' scopes), and the last to end restores the old
/// handlers. `on == false` makes an inert scope. Not thread-safe to open: open it on the main thread.
class StopSignalScope {
 public:
  explicit StopSignalScope(bool on);
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  bool on_;
};

/// The signal recorded since the outermost open scope opened, or 0.
int StopSignal();

}  // namespace gouge::dem
