#!/usr/bin/env python3
"""PyTorch reference of clarifind's masked role-value Transformer, for speed only.

The same network as crates/neural/src/transformer.rs (LINK's encoder: post-norm, 2 layers,
4 heads, d = 200, feed-forward 512, ReLU, dropout 0.1; type + value embeddings, no
positions; the output at the mask token through a linear head, scored against every value
embedding plus a per-value bias; smoothed binary cross-entropy), written the way a plain
PyTorch user would write it (nn.TransformerEncoderLayer, torch.optim.Adam,
clip_grad_norm_), on the exact token batches of `cargo bench -p clarifind-neural`, which
`cargo run --release -p clarifind-neural --example bench_batches -- FILE` writes.

Three workloads, as the Rust bench measures them:
  decision_batched     one information-gain decision, each model call one forward pass
  decision_one_by_one  the same decision, one evidence set per forward pass
  training_step        forward, backward, clipping and Adam on the 128-example batch

Prints one JSON object: median milliseconds per workload and schema.

    python3 bench/transformer_reference.py BATCHES.json --threads 1
"""

import argparse
import json
import statistics
import time

import torch
from torch import nn


class Transformer(nn.Module):
    def __init__(self, num_types, num_values, c):
        super().__init__()
        d = c["d_model"]
        self.num_values = num_values
        self.type_emb = nn.Embedding(num_types + 1, d)
        self.value_emb = nn.Embedding(num_values + 2, d)
        layer = nn.TransformerEncoderLayer(
            d, c["heads"], c["feed_forward"], c["dropout"], batch_first=True
        )
        self.encoder = nn.TransformerEncoder(layer, c["layers"], enable_nested_tensor=False)
        self.drop = nn.Dropout(c["dropout"])
        self.head = nn.Linear(d, d)
        self.value_bias = nn.Parameter(torch.zeros(num_values))

    def forward(self, types, values, padding):
        x = self.drop(self.type_emb(types) + self.value_emb(values))
        x = self.encoder(x, src_key_padding_mask=padding)
        h = self.head(x[:, 0])
        return h @ self.value_emb.weight[: self.num_values].T + self.value_bias


def pad(rows, num_types, num_values):
    """Rows of token ids -> padded tensors and the padding mask, as clarifind encodes."""
    length = max(len(r["types"]) for r in rows)
    types = torch.full((len(rows), length), num_types, dtype=torch.long)
    values = torch.full((len(rows), length), num_values + 1, dtype=torch.long)
    padding = torch.ones((len(rows), length), dtype=torch.bool)
    for i, r in enumerate(rows):
        n = len(r["types"])
        types[i, :n] = torch.tensor(r["types"])
        values[i, :n] = torch.tensor(r["values"])
        padding[i, :n] = False
    return types, values, padding


def distributions(model, batch, offsets, sizes):
    """What the knowledge-model call returns: P(v | evidence) over the query type."""
    types, values, padding, query = batch
    logits = model(types, values, padding)
    s = torch.sigmoid(logits[:, offsets[query] : offsets[query] + sizes[query]])
    return s / s.sum(dim=1, keepdim=True)


def median_ms(f, repeats, warmup=3):
    for _ in range(warmup):
        f()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times)


def run(schema, c, repeats):
    torch.manual_seed(0)
    nt, nv = schema["num_types"], schema["num_values"]
    model = Transformer(nt, nv, c)
    offsets, sizes = schema["offsets"], schema["sizes"]
    calls = [(*pad(call["rows"], nt, nv), call["query"]) for call in schema["decision"]]
    singles = [
        [(*pad([r], nt, nv), call["query"]) for r in call["rows"]] for call in schema["decision"]
    ]

    model.eval()

    def batched():
        with torch.no_grad():
            for b in calls:
                distributions(model, b, offsets, sizes)

    def one_by_one():
        with torch.no_grad():
            for call in singles:
                for b in call:
                    distributions(model, b, offsets, sizes)

    out = {
        "decision_batched": median_ms(batched, repeats),
        "decision_one_by_one": median_ms(one_by_one, max(repeats // 4, 5)),
    }

    rows = schema["training"]
    types, values, padding = pad(rows, nt, nv)
    eps = c["label_smoothing"]
    y = torch.full((len(rows), nv), eps / nv)
    for i, r in enumerate(rows):
        y[i, r["targets"]] = 1 - eps + eps / nv
    w = torch.tensor([r["weight"] for r in rows])
    opt = torch.optim.Adam(model.parameters(), lr=1e-4, eps=1e-8)
    bce = nn.BCEWithLogitsLoss(reduction="none")
    model.train()

    def step():
        opt.zero_grad()
        logits = model(types, values, padding)
        loss = (bce(logits, y).mean(dim=1) * w).sum() / w.sum()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()

    out["training_step"] = median_ms(step, max(repeats // 2, 5))
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("batches", help="JSON written by the bench_batches example")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--repeats", type=int, default=60)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    doc = json.load(open(a.batches))
    result = {
        "torch": torch.__version__,
        "threads": torch.get_num_threads(),
        "paper": run(doc["paper"], doc["config"], a.repeats),
        "open": run(doc["open"], doc["config"], a.repeats),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
