#!/usr/bin/env bash
# Wall-time overhead of each output kind, and bytes written per snapshot, on a scene (default: the
# quick scene). Runs the scene with its [output] table rewritten four ways, REPEATS times each,
# interleaved (so that load from other jobs on the machine spreads over all variants):
#   none   time series only (timeseries.csv; always written)
#   hdf5   + run.h5 and HDF5 snapshots every PERIOD of shear strain
#   vtk    + VTK files and .pvd collections every PERIOD
#   both   + both every PERIOD
# and prints the median and the spread (min..max) of the wall time per variant, the overhead of the
# median against `none`, the time the run itself measured in its writers (summary.txt, "output:"
# line: robust against load from other jobs, which the wall-time difference is not), and the bytes
# per snapshot of each kind.
#
#   bash bench/output_overhead.sh [SCENE] [REPEATS] [PERIOD]     # defaults: data/scenes/quick.toml 2 0.01
#   GOUGE=build-out/apps/gouge bash bench/output_overhead.sh
#   VARIANTS="both" bash bench/output_overhead.sh        # only some variants (the writer-time line
#                                                         # needs no `none` run)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
scene="${1:-$here/data/scenes/quick.toml}"
repeats="${2:-2}"
period="${3:-0.01}"
gouge="${GOUGE:-$here/build/apps/gouge}"
work="${BENCH_DIR:-$(mktemp -d /tmp/gouge_output_bench.XXXXXX)}"
mkdir -p "$work"
[ -x "$gouge" ] || { echo "bench: $gouge is not built (set GOUGE=path/to/gouge)" >&2; exit 2; }

variant_scene() {  # name -> scene file with the [output] keys of that variant
  local name="$1" out="$work/$1.toml" keys
  case "$name" in
    none) keys="hdf5 = false\nvtk = false" ;;
    hdf5) keys="hdf5 = true\nsnapshot_strain = $period\nvtk = false" ;;
    vtk)  keys="hdf5 = false\nvtk = true\nvtk_strain = $period" ;;
    both) keys="hdf5 = true\nsnapshot_strain = $period\nvtk = true\nvtk_strain = $period" ;;
  esac
  # drop the scene's own output-kind keys, add the variant's at the top of [output]
  sed -E '/^(hdf5|vtk|vtk_strain|snapshot_strain)[[:space:]]*=/d' "$scene" |
    sed -E "s/^\[output\]/[output]\n$keys/" > "$out"
  echo "$out"
}

read -r -a variants <<< "${VARIANTS:-none hdf5 vtk both}"
for v in "${variants[@]}"; do variant_scene "$v" > /dev/null; done
echo "bench: $scene, $repeats repeats, snapshots every $period strain, $(nproc) cores, work in $work" >&2
for r in $(seq 1 "$repeats"); do
  for v in "${variants[@]}"; do
    dir="$work/run_${v}_$r"
    rm -rf "$dir"
    t0=$(date +%s.%N)
    OMP_NUM_THREADS=1 "$gouge" run "$work/$v.toml" --out "$dir" --quiet > "$dir.log" 2>&1
    t1=$(date +%s.%N)
    echo "$v $r $(echo "$t1 - $t0" | bc)" >> "$work/times.txt"
    echo "bench: $v repeat $r: $(echo "$t1 - $t0" | bc) s" >&2
  done
done

/usr/bin/python3 - "$work" "$repeats" <<'PY'
import glob, os, statistics, sys
work, repeats = sys.argv[1], int(sys.argv[2])
times = {}
for line in open(os.path.join(work, "times.txt")):
    v, r, t = line.split()
    times.setdefault(v, []).append(float(t))
base = statistics.median(times["none"]) if "none" in times else None
print(f"{'variant':8} {'median s':>9} {'min..max s':>17} {'overhead':>9}")
for v in ("none", "hdf5", "vtk", "both"):
    if v not in times:
        continue
    t = times[v]
    m = statistics.median(t)
    overhead = f"{100 * (m - base) / base:8.2f}%" if base else "       -"
    print(f"{v:8} {m:9.2f} {min(t):8.2f}..{max(t):<8.2f} {overhead}")
import re
print("time in the writers, as the runs measured it (median, min..max over repeats, % of each run's wall time):")
for v in ("hdf5", "vtk", "both"):
    if v not in times:
        continue
    shares, h5s, vtks = [], [], []
    for r in range(1, repeats + 1):
        text = open(os.path.join(work, f"run_{v}_{r}", "summary.txt")).read()
        m = re.search(r"output: run.h5 ([\d.]+) s \(([\d.]+) %\), vtk ([\d.]+) s \(([\d.]+) %\)", text)
        shares.append(float(m.group(2)) + float(m.group(4)))
        h5s.append(float(m.group(2)))
        vtks.append(float(m.group(4)))
    print(f"  {v:6} {statistics.median(shares):6.2f} %  ({min(shares):.2f}..{max(shares):.2f}); "
          f"of which run.h5 {statistics.median(h5s):.2f} %, vtk {statistics.median(vtks):.2f} %")
def size(pattern):
    files = glob.glob(pattern)
    return (sum(os.path.getsize(f) for f in files) / len(files), len(files)) if files else (0, 0)
run = os.path.join(work, "run_both_1" if "both" in times else f"run_{sorted(times)[0]}_1")
for label, pattern in (("particles_*.vtu", "vtk/particles_*.vtu"), ("contacts_*.vtp", "vtk/contacts_*.vtp"),
                       ("plates_*.vtp", "vtk/plates_*.vtp"), ("snapshots/*.h5", "snapshots/*.h5")):
    mean, n = size(os.path.join(run, pattern))
    print(f"bytes per snapshot, {label:16}: {mean / 1e3:9.1f} kB (mean of {n})")
print(f"run.h5 (time series + links): {os.path.getsize(os.path.join(run, 'run.h5')) / 1e3:.1f} kB")
PY
