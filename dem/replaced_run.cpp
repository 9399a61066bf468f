#include "dem/replaced_run.h"

#include <system_error>

#include "common/input_error.h"

namespace gouge::dem {

namespace fs = std::filesystem;

void ReplacedRun::MoveAside(const fs::path& dir) {
  const fs::path aside = dir / kAside;
  std::error_code ec;
  if (fs::exists(aside, ec)) {
    throw InputError("command line", "--force", dir.string(),
                     aside.string() + " holds a run that an earlier --force replaced by one that never wrote a "
                                      "restart file: move its files back into the folder, or delete it, first");
  }
  fs::create_directory(aside, ec);
  if (ec) throw InputError("command line", "--out", dir.string(), "cannot create " + aside.string() + ": " + ec.message());
  dir_ = dir;
  pending_ = true;
  for (const char* name : kOutputs) {
    if (!fs::exists(dir / name, ec)) continue;
    fs::rename(dir / name, aside / name, ec);
    if (ec) {
      Restore();
      throw InputError("command line", "--out", dir.string(), "cannot move " + (dir / name).string() +
                                                                  " aside: " + ec.message());
    }
  }
}

void ReplacedRun::Discard() {
  if (!pending_) return;
  pending_ = false;
  std::error_code ec;
  fs::remove_all(dir_ / kAside, ec);
}

bool ReplacedRun::Restore() {
  if (!pending_) return true;
  pending_ = false;
  const fs::path aside = dir_ / kAside;
  bool ok = true;
  std::error_code ec;
  // the failed run's last good state stays for inspection, beside the earlier run's restart files
  // (resume never picks failed.restart)
  const fs::path failed = dir_ / "restart" / "failed.restart";
  if (fs::exists(failed, ec)) {
    fs::create_directories(aside / "restart", ec);
    fs::rename(failed, aside / "restart" / "failed.restart", ec);
  }
  for (const char* name : kOutputs) {
    if (!fs::exists(aside / name, ec)) {
      fs::remove_all(dir_ / name, ec);  // the new run's own, where the earlier run had none
      continue;
    }
    fs::remove_all(dir_ / name, ec);
    fs::rename(aside / name, dir_ / name, ec);
    ok = ok && !ec;
  }
  if (ok) fs::remove_all(aside, ec);
  return ok;
}

}  // namespace gouge::dem
