#!/usr/bin/env bash
# Rebuilds every derived artifact the repository ships, from ../shared/data/raw:
# the corpus build, the coverage report, the Co-Occur models and the corpus results.
# Every number in docs/corpus.md and docs/results.md comes from this script.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
raw=${1:-../shared/data/raw}

$bin corpus build --raw "$raw" --out corpus --seed 0
$bin corpus stats --corpus corpus --out docs/corpus.md

# The paper's Co-Occur rule (mean of per-feature frequencies) and the naive-Bayes
# product, both with Laplace smoothing 1. Theta is then chosen on the validation split:
# the midpoint between the mean room confidence of correct and incorrect predictions.
theta_for() { # model file -> midpoint threshold on validation
  $bin eval corpus --corpus corpus --split validation --model "$1" --json target/theta.json >/dev/null
  python3 -c 'import json; r = json.load(open("target/theta.json"))[-1]["room"]; print(round((r["confidence_correct"]["mean"] + r["confidence_incorrect"]["mean"]) / 2, 2))'
}
mkdir -p target
for combine in mean product; do
  out=models/cooccur.json; [ "$combine" = mean ] && out=models/cooccur-mean.json
  $bin train --model cooccur --corpus corpus --combine $combine --smoothing 1 --out "$out"
  theta=$(theta_for "$out")
  $bin train --model cooccur --corpus corpus --combine $combine --smoothing 1 --threshold "$theta" --out "$out"
  echo "$combine: theta $theta"
done

$bin eval corpus --corpus corpus --split validation \
  --model models/cooccur-mean.json --model models/cooccur.json --out target/validation.md
$bin eval corpus --corpus corpus --split test \
  --model models/cooccur-mean.json --model models/cooccur.json --out target/test.md
python3 - <<'PY'
import re
val = open("target/validation.md").read()
test = open("target/test.md").read()
doc = open("docs/results.md").read()
def put(doc, name, body):
    return re.sub(rf"(<!-- {name}:begin -->\n).*?(<!-- {name}:end -->)", lambda m: m.group(1) + body + m.group(2), doc, flags=re.S)
doc = put(doc, "validation", val)
doc = put(doc, "test", test)
open("docs/results.md", "w").write(doc)
PY
echo "regenerated corpus/, models/, docs/corpus.md, docs/results.md"
