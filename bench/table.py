#!/usr/bin/env python3
"""The side-by-side table of bench/compare.sh from its JSON files (milliseconds)."""

import json
import pathlib
import sys

out = pathlib.Path(sys.argv[1])
threads = sys.argv[2:]
torch = {t: json.loads((out / f"torch-{t}.json").read_text()) for t in threads}
rust = {t: json.loads((out / f"rust-{t}.json").read_text()) for t in threads}

# (label, clarifind key, candle-ops key, PyTorch key)
rows = [
    ("decision, batched", "information_gain_decision/transformer_batched_{s}",
     "information_gain_decision/transformer_batched_candle_{s}", "decision_batched"),
    ("decision, one set per call", "information_gain_decision/transformer_one_by_one_{s}",
     "information_gain_decision/transformer_one_by_one_candle_{s}", "decision_one_by_one"),
    ("training step, batch 128", "training_step_128/transformer_{s}",
     "training_step_128/transformer_candle_{s}", "training_step"),
]

print(f"PyTorch {torch[threads[0]]['torch']}; milliseconds, median; best = fastest thread count.")
print()
head = ["workload", "schema"]
for t in threads:
    head += [f"clarifind {t}t", f"candle ops {t}t", f"PyTorch {t}t"]
head += ["clarifind best / PyTorch best"]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * 2 + "---:|" * (len(head) - 2))
for label, ours, candle, ref in rows:
    for s in ["paper", "open"]:
        cells = [label, s]
        best_ours, best_ref = float("inf"), float("inf")
        for t in threads:
            a = rust[t].get(ours.format(s=s))
            c = rust[t].get(candle.format(s=s))
            p = torch[t][s][ref]
            best_ours = min(best_ours, a if a is not None else float("inf"))
            best_ref = min(best_ref, p)
            cells += [f"{a:.2f}" if a is not None else "–", f"{c:.2f}" if c is not None else "–",
                      f"{p:.2f}"]
        cells.append(f"{best_ours / best_ref:.2f}")
        print("| " + " | ".join(cells) + " |")
