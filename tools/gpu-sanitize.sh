#!/usr/bin/env bash
# compute-sanitizer alone, for a device call too short for the whole suite (carry [".carry/gpu"],
# staged by tools/gpu-suite.sh build and gzipped by gpu-batch.sh pack): memcheck over the GPU
# tests the suite runs it on (tools/gpu-suite.sh, part 4), then racecheck and synccheck over the
# GPU builder's tests (their one-block tail kernels share memory across __syncthreads).
#   there:  tools/gpu-sanitize.sh [MEMCHECK_S] [OTHER_S]      logs to $OUT, a line per tool
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT=${OUT:-/tmp/gpu-sanitize}
mkdir -p "$OUT"
cd "$ROOT/.carry/gpu" || exit 1
for g in bin/*.gz lib/*.gz; do [ -f "${g%.gz}" ] || { gunzip -k "$g" && chmod +x "${g%.gz}"; }; done
export LD_LIBRARY_PATH=$PWD/lib; nvidia-smi --query-gpu=name --format=csv,noheader; date -u
F='Gpu*:-GpuErrors*:GpuMultiDevice.NoSuchDevice*:GpuRender.EveryScene*:GpuRender.Golden*:GpuTrace*:GpuRender.Generated*'
s=$(date +%s); timeout "${1:-170}" compute-sanitizer --tool memcheck --error-exitcode 99 bin/gpurt_gpu_tests --gtest_filter="$F" > "$OUT"/memcheck.log 2>&1; echo "memcheck rc $? $(($(date +%s)-s)) s"; grep -E "ERROR SUMMARY|tests ran|PASSED|FAILED" "$OUT"/memcheck.log | tail -4
for t in racecheck synccheck; do s=$(date +%s); timeout "${2:-60}" compute-sanitizer --tool $t --error-exitcode 99 bin/gpurt_gpu_tests --gtest_filter='GpuBvhBuild*' > "$OUT"/$t.log 2>&1; echo "$t rc $? $(($(date +%s)-s)) s"; grep -E "(ERROR|RACECHECK) SUMMARY|tests ran|PASSED|FAILED" "$OUT"/$t.log | tail -4; done
