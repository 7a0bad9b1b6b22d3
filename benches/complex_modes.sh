#!/usr/bin/env bash
# Complex modes of the shipped 1,162-DOF actuator by projection against its real modes.
#
# The baseline actuator (cases/baseline.json, Rayleigh damping only: real modes) and the same
# design with a loss factor of 0.02 on its compliant segment (non-proportional: complex modes by
# projection on 2·modes + 4 undamped modes plus static correction vectors). Prints the best of
# RUNS analysis times (mesh + assembly + solve + post-processing, from `analyze --timings`;
# report writing excluded) and their ratio, and the same design's full solve by shift-invert
# Arnoldi (`--complex-solver full`) with its largest damping-ratio difference from the projection.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-5}
cargo build --release --quiet
BIN=target/release/flapmodal
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
python3 - "$TMP/baseline-lossy.json" <<'PY'
import json, sys
d = json.load(open("cases/baseline.json"))
d["name"] = "baseline-lossy"
d["actuator"]["compliant_segment"]["loss_factor"] = 0.02
json.dump(d, open(sys.argv[1], "w"), indent=1)
PY
best() {
  local file=$1 best=1e9
  shift
  for _ in $(seq "$RUNS"); do
    t=$("$BIN" analyze "$file" "$@" --out "$TMP/out" --timings 2>&1 >/dev/null |
      sed -n 's/.*mesh \([0-9.]*\) s, assembly \([0-9.]*\) s, solve \([0-9.]*\) s, post-processing \([0-9.]*\) s.*/\1 \2 \3 \4/p' |
      awk '{print $1 + $2 + $3 + $4}')
    best=$(awk -v a="$best" -v b="$t" 'BEGIN {print (b < a) ? b : a}')
  done
  echo "$best"
}
real=$(best cases/baseline.json)
complex=$(best "$TMP/baseline-lossy.json")
full=$(best "$TMP/baseline-lossy.json" --complex-solver full)
"$BIN" analyze "$TMP/baseline-lossy.json" --out "$TMP/out" --json >"$TMP/projection.json"
"$BIN" analyze "$TMP/baseline-lossy.json" --out "$TMP/out" --json --complex-solver full >"$TMP/full.json"
method=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["complex_modes"])' "$TMP/projection.json")
full_method=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["complex_modes"])' "$TMP/full.json")
dzeta=$(python3 - "$TMP/projection.json" "$TMP/full.json" <<'PY'
import json, sys
p, f = (json.load(open(x))["modes"] for x in sys.argv[1:3])
z = lambda ms: [m["damping_ratio"] for m in ms if m["kind"] in ("elastic", "mechanism")]
print(max(abs(a - b) / b for a, b in zip(z(p), z(f))))
PY
)
printf 'real modes     %8.3f s\ncomplex modes  %8.3f s   (%s)\nratio          %8.2f\nfull solve     %8.3f s   (%s)\nmax |Δζ|/ζ projection vs full: %.2e\n' \
  "$real" "$complex" "$method" "$(awk -v a="$complex" -v b="$real" 'BEGIN {print a / b}')" \
  "$full" "$full_method" "$dzeta"
