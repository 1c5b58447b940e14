#!/usr/bin/env bash
# compute-sanitizer alone, for a device call too short for the whole suite (carry [".carry/gpu"],
# staged by tools/gpu-suite.sh build, gzipped or not): memcheck over the GPU tests the suite
# runs it on (tools/gpu-suite.sh, part 4), then racecheck and synccheck over the GPU builder's
# tests (their one-block tail kernels share memory across __syncthreads).
#   there:  tools/gpu-sanitize.sh [MEMCHECK_S] [OTHER_S]      logs to $OUT, a line per tool
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT=${OUT:-/tmp/gpu-sanitize}
mkdir -p "$OUT"
cd "$ROOT/.carry/gpu" || exit 1
for g in bin/*.gz lib/*.gz; do
    [ -f "$g" ] || continue
    [ -f "${g%.gz}" ] || { gunzip -k "$g" && chmod +x "${g%.gz}"; }
done
export LD_LIBRARY_PATH=$PWD/lib
nvidia-smi --query-gpu=name --format=csv,noheader
date -u
filter='Gpu*:-GpuErrors*:GpuMultiDevice.NoSuchDevice*:GpuRender.EveryScene*:GpuRender.Golden*:GpuTrace*:GpuRender.Generated*'
run() {  # tool, seconds, gtest filter
    local s
    s=$(date +%s)
    timeout "$2" compute-sanitizer --tool "$1" --error-exitcode 99 bin/gpurt_gpu_tests --gtest_filter="$3" \
        >"$OUT/$1.log" 2>&1
    echo "$1 rc $? $(($(date +%s) - s)) s"
    grep -E "(ERROR|RACECHECK) SUMMARY|tests ran|PASSED|FAILED" "$OUT/$1.log" | tail -4
}
run memcheck "${1:-170}" "$filter"
run racecheck "${2:-60}" 'GpuBvhBuild*'
run synccheck "${2:-60}" 'GpuBvhBuild*'
