#!/usr/bin/env bash
# Trains the three neural knowledge models on corpus/ and writes models/<kind>.json with
# its safetensors weights; logs (per-epoch loss and validation HIT) go to target/train-*.log.
# Deterministic for a seed on one machine. The Transformer (both of its runs) takes about
# 30 minutes on the open corpus (one core). The shipped TuckER and NaLP files predate the
# open vocabulary (they were trained on the paper-schema corpus); rerunning this script for
# them trains them on the open corpus (NaLP: many hours at 76 examples per second).
#
#   scripts/train-neural.sh [transformer|transformer-lr1e-4|nalp|tucker ...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
mkdir -p target/checkpoints
kinds=("$@"); [ ${#kinds[@]} -eq 0 ] && kinds=(transformer tucker nalp)
for kind in "${kinds[@]}"; do
  case $kind in
    # The Transformer ships as a pair (docs/models.md): its training-split run,
    # models/transformer-train.json, whose validation scores choose θ and the ensemble's
    # weights, then the final fit, models/transformer.json: the same recipe on every split
    # for the first run's best epoch count, with its θ, which the robot runs.
    # On the open corpus (86k instances with sparse views) an epoch takes about 1.5
    # minutes on one core with the hand-written pass (RAYON_NUM_THREADS=1 is the faster
    # setting on 2 cores, docs/benchmarks.md): lr 1e-3 (as good as LINK's 1e-4 on the
    # paper corpus in a third of the epochs, docs/models.md), up to 12 epochs, patience 2.
    # Both runs validate and keep a moving average of the weights (decay 0.9995 per step,
    # about the last 2,000 of an epoch's 1,635 steps): the weights themselves wander from
    # epoch to epoch, and the final fit keeps its last epoch unvalidated (docs/models.md).
    transformer)
      RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-1} $bin train --model transformer --corpus corpus \
        --out models/transformer-train.json --seed 0 --fresh \
        --checkpoint target/checkpoints/transformer-train --learning-rate 1e-3 --patience 2 \
        --epochs 12 --average-decay 0.9995 2>&1 | tee target/train-transformer-train.log
      read -r epochs threshold lr decay < <(python3 -c '
import json
m = json.load(open("models/transformer-train.json"))
print(m["report"]["best_epoch"], m["threshold"], m["train"]["learning_rate"], m["train"]["average_decay"])')
      RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-1} $bin train --model transformer --corpus corpus \
        --out models/transformer.json --seed 0 --fresh \
        --checkpoint target/checkpoints/transformer-final --fit-on all --epochs "$epochs" \
        --threshold "$threshold" --learning-rate "$lr" --average-decay "$decay" 2>&1 | tee target/train-transformer-final.log
      # The shipped Transformer's pins (crates/neural/tests/shipped_transformer.rs): its
      # distributions on a few evidence sets by the candle reference path, which the
      # hand-written pass must match.
      cargo run -q --release -p clarifind-neural --example pin_transformer -- \
        models/transformer.json crates/neural/tests/fixtures/shipped-transformer.json
      continue ;;
    # The same at LINK's lr 1e-4 on the training split, for comparison (docs/models.md).
    transformer-lr1e-4) $bin train --model transformer --corpus corpus --out target/transformer-lr1e-4.json \
        --seed 0 --fresh --checkpoint target/checkpoints/transformer-lr1e-4 --learning-rate 1e-4 --patience 5 2>&1 | tee target/train-transformer-lr1e-4.log
      continue ;;
    tucker) extra=(--patience 5) ;;
    nalp) extra=(--patience 5) ;;
    *) echo "unknown model kind $kind" >&2; exit 2 ;;
  esac
  $bin train --model "$kind" --corpus corpus --out "models/$kind.json" --seed 0 --fresh \
    --checkpoint "target/checkpoints/$kind" "${extra[@]}" 2>&1 | tee "target/train-$kind.log"
done
