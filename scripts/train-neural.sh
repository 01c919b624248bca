#!/usr/bin/env bash
# Trains the three neural knowledge models on corpus/ and writes models/<kind>.json with
# its safetensors weights; logs (per-epoch loss and validation HIT) go to target/train-*.log.
# Deterministic for a seed on one machine. The Transformer takes about 45 minutes on 2 CPU
# cores on the open corpus. The shipped TuckER and NaLP files predate the open vocabulary
# (they were trained on the paper-schema corpus); rerunning this script for them trains
# them on the open corpus (NaLP: many hours at 76 examples per second).
#
#   scripts/train-neural.sh [transformer|transformer-final|nalp|tucker ...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
mkdir -p target/checkpoints
kinds=("$@"); [ ${#kinds[@]} -eq 0 ] && kinds=(transformer tucker nalp)
for kind in "${kinds[@]}"; do
  case $kind in
    # On the open corpus (75k instances, 180k masked examples with sparse views) an epoch
    # takes about 10 minutes on 2 cores, so LINK's lr 1e-4 for up to 100 epochs is out of
    # reach: lr 1e-3 (as good on the paper corpus in a third of the epochs, docs/models.md),
    # at most 4 epochs (the best validation epoch of a first 8-epoch run was the 3rd).
    transformer) extra=(--learning-rate 1e-3 --patience 2 --epochs 4) ;;
    # The same at lr 1e-3: as good on validation in a third of the epochs (docs/models.md).
    transformer-lr1e-3) $bin train --model transformer --corpus corpus --out target/transformer-lr1e-3.json \
        --seed 0 --fresh --checkpoint target/checkpoints/transformer-lr1e-3 --learning-rate 1e-3 --patience 5 2>&1 | tee target/train-transformer-lr1e-3.log
      continue ;;
    # The final fit (docs/models.md): models/transformer.json's recipe on every split for
    # its best epoch count, with its θ, into target/ (not shipped).
    transformer-final)
      read -r epochs threshold lr < <(python3 -c '
import json
m = json.load(open("models/transformer.json"))
print(m["report"]["best_epoch"], m["threshold"], m["train"]["learning_rate"])')
      $bin train --model transformer --corpus corpus --out target/transformer-final.json --seed 0 \
        --fresh --checkpoint target/checkpoints/transformer-final --fit-on all --epochs "$epochs" \
        --threshold "$threshold" --learning-rate "$lr" 2>&1 | tee target/train-transformer-final.log
      continue ;;
    tucker) extra=(--patience 5) ;;
    nalp) extra=(--patience 5) ;;
    *) echo "unknown model kind $kind" >&2; exit 2 ;;
  esac
  $bin train --model "$kind" --corpus corpus --out "models/$kind.json" --seed 0 --fresh \
    --checkpoint "target/checkpoints/$kind" "${extra[@]}" 2>&1 | tee "target/train-$kind.log"
done
