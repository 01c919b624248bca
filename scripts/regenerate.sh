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
# product, both with Laplace smoothing 1; theta is chosen on the validation split below.
$bin train --model cooccur --corpus corpus --combine mean --smoothing 1 --threshold 0.52 --out models/cooccur-mean.json
$bin train --model cooccur --corpus corpus --combine product --smoothing 1 --threshold 0.66 --out models/cooccur.json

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
