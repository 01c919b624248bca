#!/usr/bin/env bash
# Rebuilds the derived artifacts the repository ships, from ../shared/data/raw and WordNet
# (Debian's wordnet-base): the open class vocabulary (data/schema.toml), the WordNet
# lexicons, the corpus build, the coverage report, the Co-Occur models, then every table
# of docs/results.md (scripts/results.sh). The neural models come from
# scripts/train-neural.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p clarifind
bin=target/release/clarifind
raw=${1:-../shared/data/raw}

# The vocabulary reads the sources through the paper's schema and writes data/schema.toml
# and the classes' WordNet kinds (data/mappings/taxonomy.tsv, for the corpus's kin
# instances); the lexicons are derived for both schemas (the open one's with its kin
# back-off, data/lexicon/wordnet-kin.tsv, and its kind back-off, wordnet-kinds.tsv, and both beside the words never guessed as
# objects, data/lexicon/wordnet-not-objects.txt); the binary embeds the schema, the
# mappings and the lexicons, so it is rebuilt after.
$bin corpus vocabulary --raw "$raw" --base data/schema-paper.toml --out data/schema.toml \
  --report docs/vocabulary.md --quiet
$bin lexicon wordnet --schema data/schema.toml --out data/lexicon/wordnet.tsv >/dev/null
$bin lexicon wordnet --schema data/schema-paper.toml --out data/lexicon/wordnet-paper.tsv >/dev/null
# Kinds of things ConceptNet names members of ("soap IsA toiletry"), from the 5.6 household
# excerpt: a description that names one and no class is any of its classes; and what things
# are used for ("pen UsedFor write"), from both files, for "the writing supplies".
$bin lexicon conceptnet --schema data/schema.toml --conceptnet-dir "$raw/conceptnet" \
  --out data/lexicon/conceptnet-kinds.tsv \
  --purposes-out data/lexicon/conceptnet-purposes.tsv >/dev/null
# Each class's nearest classes in the word vectors (data/mappings/neighbours.tsv, for the
# corpus's neighbour instances), when scripts/fetch-glove.sh has fetched them; without them
# the committed list is kept (it then lacks any class the vocabulary has just added).
# Vectors that are there but unreadable stop the script.
if [ -f models/glove/vectors.npy ] || [ -n "${CLARIFIND_GLOVE:-}" ]; then
  $bin corpus neighbours --schema data/schema.toml --out data/mappings/neighbours.tsv
else
  echo "no word vectors (scripts/fetch-glove.sh): data/mappings/neighbours.tsv kept as committed" >&2
fi
cargo build --release -q -p clarifind

$bin corpus build --raw "$raw" --out corpus --seed 0
$bin corpus stats --corpus corpus --out docs/corpus.md

# The paper's Co-Occur rule (mean of per-feature frequencies) and the naive-Bayes
# product, both with Laplace smoothing 1; the product's room queries with the m-estimate
# of 3 pseudo-instances, chosen on the validation split (docs/models.md). Theta is then
# chosen on the validation split: the midpoint between the mean room confidence of
# correct and incorrect predictions.
theta_for() { # model file -> midpoint threshold on validation
  $bin eval corpus --corpus corpus --split validation --model "$1" --json target/theta.json >/dev/null
  python3 -c 'import json; r = json.load(open("target/theta.json"))[-1]["room"]; print(round((r["confidence_correct"]["mean"] + r["confidence_incorrect"]["mean"]) / 2, 2))'
}
mkdir -p target
shrinkage_for() { [ "$1" = product ] && echo "--shrinkage room=3"; true; }
for combine in mean product; do
  out=models/cooccur.json; [ "$combine" = mean ] && out=models/cooccur-mean.json
  # shellcheck disable=SC2046 # shrinkage_for gives zero or two words
  $bin train --model cooccur --corpus corpus --combine $combine --smoothing 1 $(shrinkage_for $combine) --out "$out"
  theta=$(theta_for "$out")
  # shellcheck disable=SC2046
  $bin train --model cooccur --corpus corpus --combine $combine --smoothing 1 $(shrinkage_for $combine) --threshold "$theta" --out "$out"
  echo "$combine: theta $theta"
done

# The ensemble of the open-vocabulary models (weights and temperature on validation;
# docs/models.md), fitted on members that have not seen the validation split. The neural
# models are retrained by scripts/train-neural.sh; the tables of docs/results.md come from
# whatever models/ holds.
scripts/heldout-models.sh
members=(--member target/heldout/cooccur.json --member target/heldout/cooccur-mean.json)
grep -q 'open-household' models/transformer.json && members+=(--member target/heldout/transformer.json)
# Written beside its members, so that the member paths in the file are their bare names,
# which then name the shipped members in models/.
$bin train --model ensemble "${members[@]}" --corpus corpus --out target/heldout/ensemble.json
cp target/heldout/ensemble.json models/ensemble.json

# The final fit: with θ and the ensemble chosen, the shipped Co-Occur files count every
# split, so that the robot knows the objects held out for validation and test too. The
# corpus tables score target/heldout/ (scripts/results.sh), never these.
for combine in mean product; do
  out=models/cooccur.json; [ "$combine" = mean ] && out=models/cooccur-mean.json
  theta=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["config"]["threshold"])' "$out")
  # shellcheck disable=SC2046
  $bin train --model cooccur --corpus corpus --fit-on all --combine $combine --smoothing 1 \
    $(shrinkage_for $combine) --threshold "$theta" --out "$out" >/dev/null
done
scripts/results.sh
echo "regenerated corpus/, models/cooccur*.json, docs/corpus.md, docs/results.md"
