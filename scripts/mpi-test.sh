#!/bin/bash
# The `mpi` feature on this machine: installs Open MPI and libclang when mpirun is missing,
# builds coldspray with `--features mpi`, runs a sweep of four coarse cases once locally
# and once under `mpirun -n 2`, and checks that the two sweep.csv tables are identical in
# every column but wall_s. Needs root only to install the packages.
#
#   scripts/mpi-test.sh            # studies in /tmp/coldspray-mpi-test
#   MPI_TEST_DIR=/some/dir scripts/mpi-test.sh
set -euo pipefail

start=$(date +%s)
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dir=${MPI_TEST_DIR:-/tmp/coldspray-mpi-test}

fail() {
    echo "mpi-test: FAILED: $*" >&2
    exit 1
}
log() { echo "mpi-test: $*"; }

if ! command -v mpirun >/dev/null; then
    log "installing libopenmpi-dev openmpi-bin libclang-dev"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update"
    apt-get install -y -qq libopenmpi-dev openmpi-bin libclang-dev >/dev/null \
        || fail "apt-get install libopenmpi-dev openmpi-bin libclang-dev"
fi
command -v python3 >/dev/null || fail "python3 is needed to compare the tables"

log "building with --features mpi"
(cd "$repo" && cargo build --release -p coldspray-cli --features mpi) || fail "build"
bin=${CARGO_TARGET_DIR:-$repo/target}/release/coldspray
[ -x "$bin" ] || fail "no binary at $bin"

sets=(--set particle.velocity_m_s=300,400,500,600 --set mesh.cells_per_diameter=4
    --set end_time_ns=40 --set output.paraview=false)
rm -rf "$dir"
mkdir -p "$dir"

log "local sweep into $dir/local"
"$bin" sweep "${sets[@]}" --out "$dir/local" || fail "local sweep"

mpi_root=()
[ "$(id -u)" = 0 ] && mpi_root=(--allow-run-as-root)
log "mpirun -n 2 sweep into $dir/mpi"
mpirun "${mpi_root[@]}" -n 2 "$bin" sweep "${sets[@]}" --out "$dir/mpi" || fail "mpirun sweep"

for d in local mpi; do
    [ -f "$dir/$d/sweep.csv" ] || fail "no $dir/$d/sweep.csv"
done
[ -f "$dir/mpi/report.html" ] || fail "no $dir/mpi/report.html"

python3 - "$dir/local/sweep.csv" "$dir/mpi/sweep.csv" <<'PY' || fail "the tables differ"
import csv, sys
a, b = (list(csv.reader(open(p, newline=""))) for p in sys.argv[1:3])
if not a or a[0] != b[0]:
    sys.exit(f"headers differ: {a[:1]} / {b[:1]}")
wall = a[0].index("wall_s")
strip = lambda t: [r[:wall] + r[wall + 1:] for r in t]
if len(a) != 5:
    sys.exit(f"expected 4 cases, got {len(a) - 1}")
bad = [(x, y) for x, y in zip(strip(a), strip(b)) if x != y] + (
    [("rows", len(a), len(b))] if len(a) != len(b) else [])
for x in bad:
    print("differs:", *x, sep="\n  ", file=sys.stderr)
if any(r[a[0].index("status")] != "ran" for r in a[1:] + b[1:]):
    sys.exit("a case did not run")
sys.exit(1 if bad else 0)
PY

log "passed: local and mpirun -n 2 tables agree (but wall_s) in $(($(date +%s) - start)) s"
