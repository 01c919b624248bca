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
    # LINK's settings except the learning rate (1e-3, not 1e-4), chosen on the validation
    # split; `scripts/train-neural.sh transformer-link` trains LINK's exact settings.
    transformer-link) $bin train --model transformer --corpus corpus --out target/transformer-link.json \
        --seed 0 --fresh --checkpoint target/checkpoints/transformer-link --patience 5 2>&1 | tee target/train-transformer-link.log
      continue ;;
    transformer) extra=(--learning-rate 1e-3 --patience 5) ;;
    tucker) extra=(--patience 5) ;;
    nalp) extra=(--patience 5) ;;
    *) echo "unknown model kind $kind" >&2; exit 2 ;;
  esac
  $bin train --model "$kind" --corpus corpus --out "models/$kind.json" --seed 0 --fresh \
    --checkpoint "target/checkpoints/$kind" "${extra[@]}" 2>&1 | tee "target/train-$kind.log"
done
