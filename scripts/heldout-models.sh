#!/usr/bin/env bash
# Writes target/heldout/: the shipped models as they are before their final fit, for
# scoring on the corpus's validation and test splits. The shipped Co-Occur files count
# every split (`--fit-on all`: the corpus splits by object, so a train-only model has never
# heard of the held-out objects); here they are recounted on the training split alone,
# with the shipped combine rule, smoothing and θ. The neural models are trained on the
# training split already and are copied, and so is the ensemble (its members are found
# beside it).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
out=target/heldout
rm -rf "$out"
mkdir -p "$out"
for m in cooccur cooccur-mean; do
  [ -f "models/$m.json" ] || continue
  read -r combine smoothing threshold < <(python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))["config"]
print(c["combine"], c["smoothing"], c["threshold"])' "models/$m.json")
  $bin train --model cooccur --corpus corpus --fit-on train --combine "$combine" \
    --smoothing "$smoothing" --threshold "$threshold" --out "$out/$m.json" >/dev/null
done
for m in ensemble transformer nalp tucker; do
  for f in models/$m.json models/$m.safetensors; do
    [ -f "$f" ] && cp "$f" "$out/"
  done
done
echo "held-out models in $out"
