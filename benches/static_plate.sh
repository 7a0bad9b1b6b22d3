#!/usr/bin/env bash
# flapmodal's static solve against CalculiX 2.20 `*STATIC` on the same exported deck: the
# cantilevered NAFEMS FV16 plate (10 m × 10 m × 0.05 m steel, edge x = 0 clamped) under a
# uniform pressure of 1 kPa, N × N shells, the same thread allowance each (--threads, default 1):
#   flapmodal: RAYON_NUM_THREADS=T flapmodal static plate.json --json --out DIR
#   ccx:       OMP_NUM_THREADS=T ccx -i plate   (deck: flapmodal export --inp --step static)
# Wall time and peak memory (maximum resident set) of each whole run (input, mesh, assembly,
# solve, stress recovery, report files) come from GNU time (/usr/bin/time -v; Debian package
# `time`). Prints DOF, flapmodal s and MB, ccx s and MB, the time ratio flapmodal / ccx, the CPU
# seconds (user + system) of each and their ratio (steadier than wall time on a shared machine),
# the memory ratio and the largest deflection of each (ccx expands S4 into one layer of C3D8I bricks, so the two differ by
# the elements' discretisation error, a fraction of a percent at these meshes).
#
# DOF = 6 (N+1)² − 6 (N+1): N = 57, 99, 158 give about 20k, 60k and 150k DOF.
#
# Usage: benches/static_plate.sh [--sizes "57 99 158"] [--threads T]
# Needs ccx (apt-get install -y calculix-ccx), GNU time (apt-get install -y time) and python3.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
sizes="57 99"
threads=1
while [ $# -gt 0 ]; do
    case "$1" in
        --sizes) sizes="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
echo "load average at the start: $(uptime | sed 's/.*load average: //')"
for tool in /usr/bin/time ccx python3; do
    command -v "$tool" >/dev/null || { echo "missing $tool (apt-get install -y time calculix-ccx python3)" >&2; exit 2; }
done
cargo build --release --manifest-path "$root/Cargo.toml"
bin="$target/release/flapmodal"
work="$target/static-bench"
mkdir -p "$work"
printf "%8s %12s %12s %10s %10s %8s %10s %8s %8s %9s %14s %14s\n" DOF flapmodal_s flapmodal_MB ccx_s ccx_MB ratio fm_cpu_s ccx_cpu_s cpu_ratio mem_ratio flapmodal_max_m ccx_max_m
for n in $sizes; do
    dir="$work/n$n"
    mkdir -p "$dir"
    cat > "$dir/plate.json" <<JSON
{
  "name": "plate-$n",
  "materials": { "steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 8000.0 } },
  "points": [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]],
  "shells": [ { "points": [0, 1, 2, 3], "thickness": 0.05, "material": "steel", "elements": [$n, $n] } ],
  "supports": [ { "at": { "line": [0, 3] }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ],
  "loads": { "pressures": [ { "shell": 0, "pressure": 1000.0 } ] }
}
JSON
    "$bin" export "$dir/plate.json" --inp "$dir/plate.inp" --step static >/dev/null
    RAYON_NUM_THREADS="$threads" /usr/bin/time -v -o "$dir/flapmodal.time" \
        "$bin" static "$dir/plate.json" --json --out "$dir/reports" > "$dir/flapmodal.json"
    (cd "$dir" && OMP_NUM_THREADS="$threads" /usr/bin/time -v -o ccx.time ccx -i plate > ccx.log 2>&1)
    python3 - "$dir" <<'PY'
import json, re, sys
d = sys.argv[1]
def timing(path):
    text = open(path).read()
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (.*)", text).group(1)
    parts = [float(p) for p in wall.split(":")]
    seconds = sum(p * 60 ** (len(parts) - 1 - i) for i, p in enumerate(parts))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1)) / 1024
    cpu = sum(float(re.search(rf"{k} time \(seconds\): (\S+)", text).group(1)) for k in ("User", "System"))
    return seconds, rss, cpu
fs, fm, fc = timing(f"{d}/flapmodal.time")
cs, cm, cc = timing(f"{d}/ccx.time")
r = json.load(open(f"{d}/flapmodal.json"))
ccx_max, inside = 0.0, False
for line in open(f"{d}/plate.dat"):
    if "displacements (vx,vy,vz)" in line:
        inside = True
        continue
    f = line.split()
    if inside and len(f) == 4:
        try:
            int(f[0])
        except ValueError:
            continue
        ccx_max = max(ccx_max, sum(float(v) ** 2 for v in f[1:]) ** 0.5)
print(f"{r['dofs']:8d} {fs:12.3f} {fm:12.1f} {cs:10.3f} {cm:10.1f} {fs / cs:8.3f} {fc:10.3f} {cc:8.3f} {fc / cc:8.3f} {fm / cm:9.3f} {r['max_displacement']:14.6e} {ccx_max:14.6e}")
PY
done
echo "load average at the end: $(uptime | sed 's/.*load average: //')"
