#!/usr/bin/env bash
# Trains the three neural knowledge models on corpus/ and writes models/<kind>.json with
# its safetensors weights; logs (per-epoch loss and validation HIT) go to target/train-*.log.
# Deterministic for a seed on one machine. Takes about an hour on 2 CPU cores.
#
#   scripts/train-neural.sh [transformer|nalp|tucker ...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
mkdir -p target/checkpoints
kinds=("$@"); [ ${#kinds[@]} -eq 0 ] && kinds=(transformer tucker nalp)
for kind in "${kinds[@]}"; do
  case $kind in
    # LINK's published settings (Adam lr 1e-4, batch 128, clipping 1.0, up to 100 epochs).
    transformer) extra=(--patience 5) ;;
    # The same at lr 1e-3: as good on validation in a third of the epochs (docs/models.md).
    transformer-lr1e-3) $bin train --model transformer --corpus corpus --out target/transformer-lr1e-3.json \
        --seed 0 --fresh --checkpoint target/checkpoints/transformer-lr1e-3 --learning-rate 1e-3 --patience 5 2>&1 | tee target/train-transformer-lr1e-3.log
      continue ;;
    tucker) extra=(--patience 5) ;;
    nalp) extra=(--patience 5) ;;
    *) echo "unknown model kind $kind" >&2; exit 2 ;;
  esac
  $bin train --model "$kind" --corpus corpus --out "models/$kind.json" --seed 0 --fresh \
    --checkpoint "target/checkpoints/$kind" "${extra[@]}" 2>&1 | tee "target/train-$kind.log"
done
