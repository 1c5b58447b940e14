#!/usr/bin/env bash
# One device call for a whole session's GPU checks (carry [".carry/gpu", ".carry/cmp"]):
# the GPU suite without `gpurt bench` (tests, CPU = GPU per scene, sanitizer), issue 12's
# feature benchmarks, the command-to-image wall time of the dragon (issue 16), and the old
# build against the new. Each part has its own time limit, so a slow one cannot starve the
# rest; logs go to $OUT, the tables last.
#   there:  [SUITE_FLAGS=--no-sanitize] tools/gpu-batch.sh [SUITE_S FEATURES_S E2E_S COMPARE_S]   (COMPARE_S 0 or absent: no comparison)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT=${OUT:-/tmp/gpu-batch}
mkdir -p "$OUT"
start=$(date +%s)
part() {  # name, seconds, command...
    local name=$1 limit=$2
    shift 2
    timeout "$limit" "$@" >"$OUT/$name.log" 2>&1
    echo "part $name: rc $? at $(($(date +%s) - start)) s" | tee -a "$OUT/parts.txt"
}
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
# shellcheck disable=SC2086
part suite "${1:-300}" env OUT="$OUT/suite" "$ROOT/tools/gpu-suite.sh" run --no-bench ${SUITE_FLAGS:-}
# The suite's summary as far as it got, should its time limit have stopped it.
cp /tmp/gpu-suite/summary.txt "$OUT/suite-summary.txt" 2>/dev/null
(cd /tmp/gpu-suite 2>/dev/null && tar czf "$OUT/suite-logs.tar.gz" --exclude='*.o' --exclude='*.png' . 2>/dev/null)
part features "${2:-120}" "$ROOT/tools/gpu-features-bench.sh" 3
e2e() {  # the dragon from the command to the closed PNG, three times (the first reads a cold file)
    cd "$ROOT/.carry/cmp" || return 1
    [ -f dragon_vrip.obj ] || gunzip -k dragon_vrip.obj.gz
    local i s e rc
    for i in 1 2 3; do
        s=$(date +%s%N)
        LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib" "$ROOT/.carry/gpu/bin/gpurt" render dragon.txt -o /tmp/e2e.png --stats >/tmp/e2e-stats.txt 2>&1
        rc=$?
        e=$(date +%s%N)
        echo "e2e run $i: $(((e - s) / 1000000)) ms wall, rc $rc"
    done
    cat /tmp/e2e-stats.txt
    nproc
}
part e2e "${3:-60}" e2e
[ "${4:-0}" -gt 0 ] && part compare "$4" "$ROOT/tools/gpu-compare.sh" run 3
echo "==== suite summary"; cat "$OUT/suite-summary.txt"
echo "==== features"; tail -12 "$OUT/features.log"
echo "==== e2e"; cat "$OUT/e2e.log"
echo "==== compare"; tail -6 "$OUT/compare.log"
echo "==== parts"; cat "$OUT/parts.txt"
