#!/usr/bin/env bash
# Writes target/heldout/: the shipped models as they are before their final fit, for
# scoring on the corpus's validation and test splits. The shipped Co-Occur files count
# every split (`--fit-on all`: the corpus splits by object, so a train-only model has never
# heard of the held-out objects); here they are recounted on the training split alone,
# with the shipped combine rule, smoothing and θ. The neural models are copied: NaLP and
# TuckER+ are trained on the training split, and so is models/transformer-train.json, the
# shipped Transformer's training-split run; and so is the ensemble (its members are found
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
  read -r combine smoothing threshold shrinkage < <(python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))["config"]
m = " ".join(f"--shrinkage {t}={v}" for t, v in c.get("shrinkage", {}).items())
print(c["combine"], c["smoothing"], c["threshold"], m)' "models/$m.json")
  # shellcheck disable=SC2086 # $shrinkage is zero or more `--shrinkage TYPE=M` words
  $bin train --model cooccur --corpus corpus --fit-on train --combine "$combine" \
    --smoothing "$smoothing" --threshold "$threshold" $shrinkage --out "$out/$m.json" >/dev/null
done
# The shipped Transformer is a final fit too (docs/models.md); its training-split run ships
# beside it as models/transformer-train.json and stands in for it here.
for m in ensemble transformer nalp tucker; do
  src=$m
  [ -f "models/$m-train.json" ] && src=$m-train
  [ -f "models/$src.json" ] || continue
  sed "s/\"weights\": \"$src.safetensors\"/\"weights\": \"$m.safetensors\"/" "models/$src.json" > "$out/$m.json"
  [ -f "models/$src.safetensors" ] && cp "models/$src.safetensors" "$out/$m.safetensors"
done
echo "held-out models in $out"
