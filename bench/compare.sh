#!/usr/bin/env bash
# clarifind's Transformer against the PyTorch reference of the same network, on the same
# token batches, one after the other on this machine, at 1 and 2 threads; prints the
# side-by-side table that docs/benchmarks.md carries.
#
# Needs Debian's PyTorch with OpenBLAS (not part of cargo test or .ci/run):
#   apt-get install python3-torch libopenblas0-pthread
# Usage: bench/compare.sh [THREADS...]      (default: 1 2)
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-/usr/bin/python3}
if [ $# -eq 0 ]; then THREADS=(1 2); else THREADS=("$@"); fi
OUT=target/bench
mkdir -p "$OUT"

if ! "$PYTHON" -c 'import torch' 2>/dev/null; then
    echo "error: $PYTHON cannot import torch; install it with" >&2
    echo "  apt-get install python3-torch libopenblas0-pthread" >&2
    exit 1
fi

echo "== token batches of the Rust bench" >&2
cargo run --quiet --release -p clarifind-neural --example bench_batches -- "$OUT/batches.json"

for t in "${THREADS[@]}"; do
    echo "== PyTorch, $t thread(s)" >&2
    OMP_NUM_THREADS=$t "$PYTHON" bench/transformer_reference.py "$OUT/batches.json" \
        --threads "$t" > "$OUT/torch-$t.json"
    echo "== clarifind (cargo bench -p clarifind-neural), $t thread(s)" >&2
    RAYON_NUM_THREADS=$t cargo bench --quiet -p clarifind-neural --bench neural -- \
        transformer > "$OUT/cargo-bench-$t.log" 2>&1
    "$PYTHON" - "$OUT/rust-$t.json" <<'PY'
import json, pathlib, sys
root = pathlib.Path("target/criterion")
out = {}
for est in root.glob("*/transformer*/new/estimates.json"):
    key = f"{est.parent.parent.parent.name}/{est.parent.parent.name}"
    out[key] = json.loads(est.read_text())["median"]["point_estimate"] / 1e6
pathlib.Path(sys.argv[1]).write_text(json.dumps(out))
PY
done

"$PYTHON" bench/table.py "$OUT" "${THREADS[@]}"
