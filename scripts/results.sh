#!/usr/bin/env bash
# Writes every table of docs/results.md (and docs/img/expressions.svg, dialogues.svg) from the shipped
# models, the shipped corpus and the Expression Dataset's development half. Needs no
# training; takes a few minutes on 2 cores.
#
#   scripts/results.sh [expression-dataset-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
data=${1:-../shared/data/expression-dataset-dev}
mkdir -p target docs/img

models=()
for m in cooccur-mean cooccur ensemble transformer nalp tucker; do
  [ -f "models/$m.json" ] && models+=(--model "models/$m.json")
done
# The corpus tables score the models trained on the open-vocabulary corpus (their schema
# is data/schema.toml); a model still on the paper's closed schema cannot read it, and its
# previous corpus figures stay in docs/results.md beside these.
# They score the held-out copies (scripts/heldout-models.sh): the shipped Co-Occur files
# have counted the validation and test splits too.
scripts/heldout-models.sh >/dev/null
open=()
for m in cooccur-mean cooccur ensemble transformer nalp tucker; do
  [ -f "target/heldout/$m.json" ] || continue
  # An ensemble's schema is its members'.
  if grep -q 'open-household' "target/heldout/$m.json" || grep -q '"clarifind-ensemble"' "target/heldout/$m.json"; then
    open+=(--model "target/heldout/$m.json")
  fi
done

$bin eval corpus --corpus corpus --split validation "${open[@]}" --out target/validation.md >/dev/null
$bin eval corpus --corpus corpus --split test "${open[@]}" --out target/test.md >/dev/null
# The user experiment played on the validation split: each held-out object asked for by its
# class alone, the simulated user answering from the instance.
$bin eval dialogues --corpus corpus --split validation "${open[@]}" --out target/dialogues.md \
  --plot docs/img/dialogues.svg >/dev/null
$bin eval dialogues --corpus corpus --split test "${open[@]}" --out target/dialogues-test.md >/dev/null
$bin eval expressions --data "$data" "${models[@]}" --out target/expressions.md \
  --json target/expressions.json --plot docs/img/expressions.svg >/dev/null
$bin eval expressions --data "$data" "${models[@]}" --use-stated-places \
  --condition base --condition informative --out target/expressions-stated.md >/dev/null
$bin eval corpus --corpus corpus --leave-out all --out target/leave-out.md >/dev/null
# The compound reading of the parser ("dish soap": soap kept by a dish), on the corpus's
# compound class names held out, with the held-out models.
$bin eval compounds --corpus corpus --split validation "${open[@]}" --out target/compounds.md >/dev/null
$bin eval compounds --corpus corpus --split test "${open[@]}" --out target/compounds-test.md >/dev/null
# The shipped (final-fit) models, as the robot runs them: breadth of everyday knowledge.
# The everyday lists, each written after the ones before had been looked at (so the older
# ones may flatter); the fourth to the eighth were committed before any model was run on
# them: the fresh measures. The same models for every list.
probed=()
for m in ensemble cooccur cooccur-mean transformer; do
  if [ -f "models/$m.json" ]; then probed+=(--model "models/$m.json"); fi
done
# next-to: the thing named with what it is next to ("the blanket next to the car").
# kinds: kinds of things named where no one thing is ("the condiments", "the hand tools").
# everyday-ninth: the ten kinds of everyday things the knowledge issue names.
lists=(everyday everyday-second everyday-third everyday-fourth everyday-fifth everyday-sixth everyday-seventh everyday-eighth next-to kinds everyday-ninth)
for list in "${lists[@]}"; do
  $bin eval everyday --probes "data/probes/$list.tsv" "${probed[@]}" --out "target/$list.md" >/dev/null
done
$bin eval parser --data "$data" --lexicon all --out target/parser.md >/dev/null
$bin eval parser --data "$data" --lexicon names-wordnet --out target/parser-general.md >/dev/null

python3 - "${lists[@]}" <<'PY'
import re, sys
doc = open("docs/results.md").read()
def put(doc, name, path):
    body = open(path).read()
    new, n = re.subn(rf"(<!-- {name}:begin -->\n).*?(<!-- {name}:end -->)",
                     lambda m: m.group(1) + body + m.group(2), doc, flags=re.S)
    if n != 1:
        raise SystemExit(f"docs/results.md has no {name} markers")
    return new
for name in ["validation", "dialogues", "dialogues-test", "test", "leave-out", "compounds", "compounds-test", *sys.argv[1:], "expressions", "expressions-stated", "parser", "parser-general"]:
    doc = put(doc, name, f"target/{name}.md")
open("docs/results.md", "w").write(doc)
PY
echo "docs/results.md and docs/img/expressions.svg regenerated"
