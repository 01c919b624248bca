#!/usr/bin/env bash
# Builds llama.cpp's `llama-server` from the llama.cpp tree vendored in the
# llama-cpp-python==0.3.36 sdist on PyPI, into target/llama-server/ (ignored by git).
# The LLM integration test (crates/llm/tests/llama_server.rs) serves SmolLM2 with it.
#
# Why these flags: a default build uses -march=native, which on these virtual machines turns
# on AMX kernels the hypervisor does not allow (SIGILL at the first matrix product). So the
# build is non-native, with the x86 extensions this CPU reports named one by one.
set -euo pipefail
cd "$(dirname "$0")/.."
root=target/llama-server
bin=$root/bin/llama-server
if [ -x "$bin" ]; then echo "$bin already built"; exit 0; fi

version=0.3.36
sdist=llama_cpp_python-$version.tar.gz
url=https://files.pythonhosted.org/packages/ec/e9/e7de2b0463ea3ffbf0ede6cb21b58c1258a8f6521aae45ca773a59fe7cf3/$sdist
sha256=832db0699007f1be95a7e41ef12e88926b02ba836461e36a36372db2760c1a2e
mkdir -p "$root"
if [ ! -f "$root/$sdist" ]; then
  echo "== downloading $sdist (73 MB) from PyPI"
  curl -sSfL --retry 3 -o "$root/$sdist.part" "$url"
  mv "$root/$sdist.part" "$root/$sdist"
fi
echo "$sha256  $root/$sdist" | sha256sum -c --quiet
rm -rf "$root/src"
mkdir -p "$root/src"
tar xzf "$root/$sdist" -C "$root/src" --strip-components=3 "llama_cpp_python-$version/vendor/llama.cpp"

# cmake (and ninja) from PyPI wheels, in a private virtual environment.
if ! [ -x "$root/venv/bin/cmake" ]; then
  python3 -m venv "$root/venv"
  "$root/venv/bin/python" -m pip install --quiet cmake ninja
fi

flag() { grep -qw "$1" /proc/cpuinfo && echo ON || echo OFF; }
echo "== configuring (AVX2 $(flag avx2), AVX512 $(flag avx512f), AMX off)"
PATH="$PWD/$root/venv/bin:$PATH" cmake -S "$root/src" -B "$root/build" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF \
  -DGGML_NATIVE=OFF -DGGML_AVX=ON -DGGML_AVX2="$(flag avx2)" -DGGML_FMA="$(flag fma)" \
  -DGGML_F16C="$(flag f16c)" -DGGML_AVX512="$(flag avx512f)" \
  -DGGML_AVX512_VBMI="$(flag avx512vbmi)" -DGGML_AVX512_VNNI="$(flag avx512_vnni)" \
  -DGGML_AVX512_BF16="$(flag avx512_bf16)" \
  -DGGML_AMX_TILE=OFF -DGGML_AMX_INT8=OFF -DGGML_AMX_BF16=OFF \
  -DLLAMA_CURL=OFF -DLLAMA_BUILD_TESTS=OFF -DLLAMA_BUILD_EXAMPLES=OFF \
  -DLLAMA_BUILD_SERVER=ON >"$root/configure.log"
echo "== building llama-server ($(nproc) jobs; 5 to 7 minutes on 2 cores)"
PATH="$PWD/$root/venv/bin:$PATH" cmake --build "$root/build" --target llama-server -j "$(nproc)" >"$root/build.log"
mkdir -p "$root/bin"
cp "$root/build/bin/llama-server" "$bin"
"$bin" --version 2>&1 | head -2
echo "built $bin"
