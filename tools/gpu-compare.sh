#!/usr/bin/env bash
# Side-by-side timing of two builds of bench/render_scene.cu on the device machine, in one
# call (issue 11's "no speed lost"): the thesis frame (111 objects, 5 lights, depth 4,
# 700x700, brute force) and the full dragon render of docs/performance.md, old and new
# binary alternated ROUNDS times, each run the median of --runs frames after 2 warm-ups.
#
#   here:   tools/gpu-compare.sh pack OLD_RENDER_SCENE NEW_RENDER_SCENE   (stages .carry/cmp)
#   there:  tools/gpu-compare.sh run [ROUNDS] [EXTRA render_scene args]   (carry .carry/cmp)
# Prints one line per run and a table last: median kernel and with-copy-back times, old/new.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CMP="$ROOT/.carry/cmp"

pack() {
    mkdir -p "$CMP"
    cp "$1" "$CMP/render_scene_old"
    cp "$2" "$CMP/render_scene_new"
    strip "$CMP"/render_scene_old "$CMP"/render_scene_new
    local b
    b=$(mktemp -d)
    local cli="$ROOT/build-cpu/cli/gpurt"  # any build's CLI writes the scene
    [ -x "$cli" ] || cli="$ROOT/build-gpu/cli/gpurt"
    "$cli" bench --tables lights --write-scene "$b" >/dev/null
    cp "$b/tablelights-o111-l5-d4.txt" "$CMP/thesis-frame.txt"
    rm -rf "$b"
    sed "s|file: .*/\(.*\.obj\)|file: dragon_vrip.obj|" "$ROOT/scenes/dragon.txt" >"$CMP/dragon.txt"
    [ -f "$CMP/dragon_vrip.obj.gz" ] || gzip -9 -c "$ROOT/../shared/meshes/dragon_vrip.obj" >"$CMP/dragon_vrip.obj.gz"
    du -sh "$CMP"
}

run() {
    local rounds=${1:-3}
    shift || true
    cd "$CMP" || exit 1
    export LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    [ -f dragon_vrip.obj ] || gunzip -k dragon_vrip.obj.gz
    local log=/tmp/gpu-compare.log
    : >"$log"
    local r which scene
    for r in $(seq 1 "$rounds"); do
        for scene in "thesis-frame.txt --accel none" "dragon.txt --accel bvh"; do
            for which in old new $(ls render_scene_* | grep -v "\.gz$" | sed -n 's/^render_scene_//p' | grep -vx 'old\|new'); do
                # shellcheck disable=SC2086
                ./render_scene_$which $scene --runs 20 --no-cpu "$@" >/tmp/cmp-run.txt 2>&1
                local k t
                k=$(sed -n 's/^gpu: kernel \([0-9.]*\) ms.*/\1/p' /tmp/cmp-run.txt)
                t=$(sed -n 's/.*with copy back \([0-9.]*\) ms.*/\1/p' /tmp/cmp-run.txt | head -1)
                echo "round $r ${scene%% *} $which kernel ${k:-FAIL} total ${t:-FAIL}" | tee -a "$log"
                [ -n "$k" ] || tail -3 /tmp/cmp-run.txt
                grep -E "^gpu film" /tmp/cmp-run.txt | sed "s/^/  $which: /" | tee -a "$log"
            done
        done
    done
    echo
    echo "================ gpu-compare ($(nvidia-smi --query-gpu=name --format=csv,noheader | head -1), $(date -u +%Y-%m-%dT%H:%MZ)) ================"
    python3 - "$log" <<'PY'
import sys, statistics as st
rows = {}
for line in open(sys.argv[1]):
    p = line.split()
    if p and p[0] == "round" and p[5] != "FAIL":
        rows.setdefault((p[2], p[3]), []).append((float(p[5]), float(p[7])))
print(f"{'scene':16} {'build':8} {'old kernel':>11} {'kernel':>9} {'/old':>6} {'old total':>10} {'total':>9} {'/old':>6}")
builds = sorted({b for (_, b) in rows if b != "old"}, key=lambda b: (b != "new", b))
for scene in ("thesis-frame.txt", "dragon.txt"):
    o = rows.get((scene, "old"), [])
    for b in builds:
        n = rows.get((scene, b), [])
        if not o or not n: print(scene, b, "missing"); continue
        ok, nk = st.median(x[0] for x in o), st.median(x[0] for x in n)
        ot, nt = st.median(x[1] for x in o), st.median(x[1] for x in n)
        print(f"{scene:16} {b:8} {ok:11.3f} {nk:9.3f} {nk/ok:6.3f} {ot:10.3f} {nt:9.3f} {nt/ot:6.3f}")
PY
}

case "${1:-}" in
    pack) shift; pack "$@" ;;
    run) shift; run "$@" ;;
    *) echo "usage: $0 pack OLD NEW | run [ROUNDS]" >&2; exit 2 ;;
esac
