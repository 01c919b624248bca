#!/usr/bin/env bash
# Writes the SmolLM2 rows of docs/results.md (base, Inf_Clar, Clar on the Expression
# Dataset's development half; then base again averaged over 7 rotations of the options,
# against letter bias) and docs/img/expressions-llm.svg.
#
# SmolLM2-135M-Instruct (Q4_1, from PyPI) served by llama.cpp's llama-server on loopback,
# both built or fetched by the scripts beside this one; clarifind talks to it through the
# HTTP engine (`--model llm:http`), as it would to a vLLM or llama.cpp server running
# Llama 3.1. About 70 minutes on 2 CPU cores (an information-gain decision scores every
# answer of every unknown question type: ~40 prompts; the rotations make every base
# prompt seven).
#
#   scripts/results-llm.sh [expression-dataset-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/data/expression-dataset-dev}
scripts/fetch-smollm2.sh
scripts/build-llama-server.sh
cargo build --release -q -p clarifind
mkdir -p target docs/img

port=${CLARIFIND_LLAMA_PORT:-18181}
target/llama-server/bin/llama-server --model models/llm/SmolLM2-135M-Instruct.Q4_1.gguf \
  --host 127.0.0.1 --port "$port" --ctx-size 4096 --parallel 1 --threads "$(nproc)" \
  >target/llama-server.log 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for _ in $(seq 240); do
  curl -sf "http://127.0.0.1:$port/health" >/dev/null && break
  kill -0 $server 2>/dev/null || { echo "llama-server exited: see target/llama-server.log" >&2; exit 1; }
  sleep 0.5
done

CLARIFIND_LLM_BASE_URL=http://127.0.0.1:$port/v1 CLARIFIND_LLM_MODEL=SmolLM2-135M-Instruct-Q4_1 \
  target/release/clarifind eval expressions --data "$data" --model llm:http \
  --condition base --condition informative --condition model-chosen \
  --out target/expressions-llm.md --json target/expressions-llm.json \
  --plot docs/img/expressions-llm.svg >/dev/null
CLARIFIND_LLM_BASE_URL=http://127.0.0.1:$port/v1 CLARIFIND_LLM_PERMUTATIONS=7 \
  CLARIFIND_LLM_MODEL="SmolLM2-135M-Instruct-Q4_1, 7 option orders" \
  target/release/clarifind eval expressions --data "$data" --model llm:http \
  --condition base --out target/expressions-llm-orders.md >/dev/null

python3 - <<'PY'
import re
doc = open("docs/results.md").read()
for name in ["expressions-llm", "expressions-llm-orders"]:
    body = open(f"target/{name}.md").read()
    doc, n = re.subn(rf"(<!-- {name}:begin -->\n).*?(<!-- {name}:end -->)",
                     lambda m: m.group(1) + body + m.group(2), doc, flags=re.S)
    if n != 1:
        raise SystemExit(f"docs/results.md has no {name} markers")
open("docs/results.md", "w").write(doc)
PY
echo "docs/results.md (expressions-llm, expressions-llm-orders) and docs/img/expressions-llm.svg regenerated"
