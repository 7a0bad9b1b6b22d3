#!/usr/bin/env bash
# flapmodal against CalculiX 2.20 on the cantilevered plate (10 m × 10 m × 0.05 m steel, edge
# x = 0 clamped; references.md), N × N shells, first 10 modes, the same thread allowance each
# (--threads, default 2):
#   flapmodal: RAYON_NUM_THREADS=T flapmodal analyze plate.json --modes 10 --json --solver sparse
#   ccx:       OMP_NUM_THREADS=T ccx -i plate   (on the deck from `flapmodal export --inp`)
# (flapmodal's sparse eigen solver itself runs on one thread by default: a second one was
# measured slower on this machine, see src/solve/sparse.rs.)
# Wall time and peak memory (maximum resident set) of each run come from GNU time (/usr/bin/time
# -v; Debian package `time`). Prints one table — DOF, flapmodal s, flapmodal MB, ccx s, ccx MB,
# time ratio, memory ratio (flapmodal / ccx), max |Δf| % over the 10 modes, and the max
# deviation of each code's first six modes from the converged thin-plate row of references.md
# (0.4179, 1.0242, 2.5627, 3.2749, 3.7271, 6.5241 Hz) — and the growth
# exponents of wall time against DOF (least-squares slope of log t on log n). CPU seconds (user +
# system) are printed too: on a shared machine they are steadier than wall time.
#
# DOF = 6 (N+1)² − 6 (N+1) (the clamped edge's nodes are fixed): N = 28, 57, 99, 158, 223 give
# about 5k, 20k, 60k, 150k and 300k DOF. ccx expands the S4 shells into bricks, so its own
# equation count is larger (it prints it in ccx.log), and its S4 is stiffer than MITC4 on
# coarse meshes: Δf shrinks with N (a few percent at N = 28 in the higher modes).
#
# Usage: benches/calculix_plate.sh [--sizes "28 57 99 158 223"] [--timeout SECONDS]
#                                  [--solver sparse|dense|auto] [--threads T]
#                                  [--skip-flapmodal] [--skip-ccx]
# Needs ccx (apt-get install -y calculix-ccx), GNU time (apt-get install -y time) and python3.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
sizes="28 57 99 158 223"
timeout_s=900
solver=sparse
threads=2
run_flapmodal=1
run_ccx=1
while [ $# -gt 0 ]; do
    case "$1" in
        --sizes) sizes="$2"; shift 2 ;;
        --timeout) timeout_s="$2"; shift 2 ;;
        --solver) solver="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        --skip-flapmodal) run_flapmodal=0; shift ;;
        --skip-ccx) run_ccx=0; shift ;;
        *) echo "unknown option $1" >&2; exit 2 ;;
    esac
done
if [ ! -x /usr/bin/time ]; then
    echo "GNU time is missing: apt-get install -y time" >&2
    exit 2
fi
if [ "$run_ccx" = 1 ] && ! command -v ccx >/dev/null; then
    echo "ccx is missing: apt-get install -y calculix-ccx (or pass --skip-ccx)" >&2
    exit 2
fi
cargo build --release --manifest-path "$root/Cargo.toml"
bin="$target/release/flapmodal"
work="$target/calculix-bench"
mkdir -p "$work"

for n in $sizes; do
    dir="$work/n$n"
    mkdir -p "$dir"
    cat > "$dir/plate.json" <<EOF
{
  "name": "plate-$n",
  "materials": { "steel": { "youngs_modulus": 2.0e11, "poisson_ratio": 0.3, "density": 8000.0 } },
  "points": [[0, 0, 0], [10, 0, 0], [10, 10, 0], [0, 10, 0]],
  "shells": [ { "points": [0, 1, 2, 3], "thickness": 0.05, "material": "steel", "elements": [$n, $n] } ],
  "supports": [ { "at": { "line": [0, 3] }, "fixed": ["ux", "uy", "uz", "rx", "ry", "rz"] } ],
  "modes": 10
}
EOF
    "$bin" export "$dir/plate.json" --inp "$dir/plate.inp" --modes 10 >/dev/null
    if [ "$run_flapmodal" = 1 ]; then
        echo "N = $n: flapmodal ($solver) ..." >&2
        rm -f "$dir/flapmodal.json"
        if ! RAYON_NUM_THREADS="$threads" timeout "$timeout_s" /usr/bin/time -v -o "$dir/flapmodal.time" \
            "$bin" analyze "$dir/plate.json" --modes 10 --json --solver "$solver" \
            --out "$dir/reports" > "$dir/flapmodal.json" 2> "$dir/flapmodal.err"; then
            echo "  flapmodal failed or timed out: $(tail -n 1 "$dir/flapmodal.err")" >&2
            rm -f "$dir/flapmodal.json"
        fi
    fi
    if [ "$run_ccx" = 1 ]; then
        echo "N = $n: ccx ..." >&2
        rm -f "$dir/plate.dat"
        if ! (cd "$dir" && OMP_NUM_THREADS="$threads" timeout "$timeout_s" /usr/bin/time -v -o ccx.time \
            ccx -i plate > ccx.log 2>&1); then
            echo "  ccx failed or timed out (see $dir/ccx.log)" >&2
            rm -f "$dir/plate.dat"
        fi
    fi
done

load="$(uptime | sed 's/.*load average: //')"
python3 - "$work" "$threads" "$load" $sizes <<'EOF'
import json, math, os, re, sys

work, threads, load = sys.argv[1], sys.argv[2], sys.argv[3]
sizes = [int(s) for s in sys.argv[4:]]
# Converged thin-plate frequencies of the first six modes (references.md, NAFEMS FV16 row).
converged = [0.4179, 1.0242, 2.5627, 3.2749, 3.7271, 6.5241]

def off_converged(freqs):
    if not freqs:
        return None
    k = min(len(freqs), len(converged))
    return max(100.0 * abs(freqs[i] - converged[i]) / converged[i] for i in range(k))

def gnu_time(path):
    """(wall s, peak MB, CPU s) from `/usr/bin/time -v`, or None."""
    if not os.path.exists(path):
        return None
    text = open(path).read()
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", text)
    user = re.search(r"User time \(seconds\): (\S+)", text)
    system = re.search(r"System time \(seconds\): (\S+)", text)
    if not wall or not rss:
        return None
    seconds = 0.0
    for part in wall.group(1).split(":"):
        seconds = 60.0 * seconds + float(part)
    cpu = float(user.group(1)) + float(system.group(1)) if user and system else None
    return seconds, int(rss.group(1)) / 1024.0, cpu

def ccx_frequencies(path):
    if not os.path.exists(path):
        return None
    freqs, inside = [], False
    for line in open(path):
        if "E I G E N V A L U E   O U T P U T" in line:
            inside = True
            continue
        if inside and ("P A R T I C I P" in line or "E F F E C T I V E" in line):
            break
        f = line.split()
        if inside and len(f) == 5 and f[0].isdigit():
            freqs.append(float(f[3]))
    return freqs or None

def flapmodal_frequencies(path):
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None
    return [m["frequency_hz"] for m in json.load(open(path))["modes"]]

def fmt(x, spec):
    if x is not None:
        return format(x, spec)
    width = int(re.match(r"\d*", spec).group(0) or 0)
    return "n/a".rjust(width)

rows, fm_fit, ccx_fit, fm_cpu, ccx_cpu = [], [], [], [], []
print()
print(f"cantilevered plate, first 10 modes, {threads} threads each; ratios are flapmodal / ccx;"
      f" load average at the end {load}")
print(f"{'N':>4} {'DOF':>8} {'flapmodal s':>12} {'flapmodal MB':>13} {'ccx s':>9} {'ccx MB':>9}"
      f" {'time ratio':>11} {'mem ratio':>10} {'max|df| %':>10} {'fm vs conv %':>13}"
      f" {'ccx vs conv %':>14} {'fm CPU s':>9} {'ccx CPU s':>10}")
for n in sizes:
    d = os.path.join(work, f"n{n}")
    dof = 6 * (n + 1) ** 2 - 6 * (n + 1)
    fm_f = flapmodal_frequencies(os.path.join(d, "flapmodal.json"))
    fm_t = gnu_time(os.path.join(d, "flapmodal.time")) if fm_f else None
    cx_f = ccx_frequencies(os.path.join(d, "plate.dat"))
    cx_t = gnu_time(os.path.join(d, "ccx.time")) if cx_f else None
    fs, fmb, fcpu = fm_t if fm_t else (None, None, None)
    cs, cmb, ccpu = cx_t if cx_t else (None, None, None)
    tr = fs / cs if fs and cs else None
    mr = fmb / cmb if fmb and cmb else None
    df = None
    if fm_f and cx_f:
        k = min(len(fm_f), len(cx_f), 10)
        df = max(100.0 * abs(cx_f[i] - fm_f[i]) / fm_f[i] for i in range(k))
    if fs:
        fm_fit.append((math.log(dof), math.log(fs)))
    if cs:
        ccx_fit.append((math.log(dof), math.log(cs)))
    if fcpu:
        fm_cpu.append((math.log(dof), math.log(fcpu)))
    if ccpu:
        ccx_cpu.append((math.log(dof), math.log(ccpu)))
    print(f"{n:>4} {dof:>8} {fmt(fs, '12.2f')} {fmt(fmb, '13.0f')} {fmt(cs, '9.2f')} {fmt(cmb, '9.0f')}"
          f" {fmt(tr, '11.3f')} {fmt(mr, '10.2f')} {fmt(df, '10.3f')} {fmt(off_converged(fm_f), '13.3f')}"
          f" {fmt(off_converged(cx_f), '14.3f')} {fmt(fcpu, '9.1f')} {fmt(ccpu, '10.1f')}")

def slope(points):
    if len(points) < 2:
        return None
    mx = sum(p[0] for p in points) / len(points)
    my = sum(p[1] for p in points) / len(points)
    sxx = sum((p[0] - mx) ** 2 for p in points)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in points)
    return sxy / sxx if sxx > 0 else None

print()
print(f"growth exponent of wall time vs DOF (t ~ n^p): flapmodal p = {fmt(slope(fm_fit), '.2f')}"
      f" ({len(fm_fit)} sizes), ccx p = {fmt(slope(ccx_fit), '.2f')} ({len(ccx_fit)} sizes)")
# The smallest mesh is dominated by fixed start-up cost (process, figures): the exponents over
# the meshes of 20k DOF and more, of wall and of CPU time, describe the asymptotic growth.
big = lambda pts: [p for p in pts if p[0] >= math.log(15000)]
print(f"  from 20k DOF up: flapmodal wall p = {fmt(slope(big(fm_fit)), '.2f')},"
      f" CPU p = {fmt(slope(big(fm_cpu)), '.2f')}; ccx wall p = {fmt(slope(big(ccx_fit)), '.2f')},"
      f" CPU p = {fmt(slope(big(ccx_cpu)), '.2f')}")
EOF
