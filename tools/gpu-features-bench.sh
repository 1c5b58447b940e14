#!/usr/bin/env bash
# Issue 12's speed targets on the device machine (docs/performance.md, "Scene format 1.2"),
# with the render_scene binary staged by `tools/gpu-compare.sh pack` (carry .carry/cmp):
#   1. samples scale linearly: the dragon at 1 and 16 samples a pixel (rays/s, time ratio);
#   2. a 1.2 file that uses no 1.2 feature is as fast as the same file marked 1.1;
#   3. an area light of n samples costs n point lights' shadow rays, and no more time.
# Each row: the median of --runs frames after 2 warm-ups (CUDA events), ROUNDS rounds alternated.
#   there:  tools/gpu-features-bench.sh [ROUNDS]
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CMP="$ROOT/.carry/cmp"
rounds=${1:-3}
cd "$CMP" || exit 1
export LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
[ -f dragon_vrip.obj ] || gunzip -k dragon_vrip.obj.gz
bin=./render_scene_new
# The dragon as 1.1 (its own file) and the same text marked 1.2.
sed '1s/.*/scene file version 1.2/' dragon.txt >dragon12.txt
# The area-light scene at 700x700 (1 sample), its 8x8 light; the same with one point light at
# the panel's centre; and with no light at all (the cost of everything but shadow rays).
sed -e 's/^width: 400/width: 700/' -e 's/^height: 300/height: 700/' "$ROOT/scenes/area_light.txt" >area64.txt
awk '/^<AreaLight>/ {print "<Light>\nposition: 0, 4, 0\ncolor: 1, 0.97, 0.9\n<end>"; skip = 1; next}
     skip && /^<end>/ {skip = 0; next} !skip' area64.txt >area1.txt
awk '/^<AreaLight>/ {skip = 1; next} skip && /^<end>/ {skip = 0; next} !skip' area64.txt >area0.txt
log=/tmp/gpu-features.log
: >"$log"
one() {  # tag, scene, args...
    local tag=$1 scene=$2
    shift 2
    "$bin" "$scene" --no-cpu --runs 10 "$@" >/tmp/gf-run.txt 2>&1
    local k rays shadow
    k=$(sed -n 's/^gpu: kernel \([0-9.]*\) ms.*/\1/p' /tmp/gf-run.txt)
    rays=$(sed -n 's/^rays: .* total \([0-9]*\) .*/\1/p' /tmp/gf-run.txt)
    shadow=$(sed -n 's/^rays: primary [0-9]* shadow \([0-9]*\) .*/\1/p' /tmp/gf-run.txt)
    echo "row $tag ${k:-FAIL} ${rays:-0} ${shadow:-0}" | tee -a "$log"
    [ -n "$k" ] || tail -3 /tmp/gf-run.txt
}
for r in $(seq 1 "$rounds"); do
    one dragon-1spp dragon.txt --accel bvh
    one dragon-16spp dragon.txt --accel bvh --spp 16
    # The same frame with a launch per sample and per four samples (KernelOptions::
    # samples_per_launch), and the older build beside it where staged (gpu-compare.sh pack).
    one dragon-16spp-pl1 dragon.txt --accel bvh --spp 16 --per-launch 1
    one dragon-16spp-pl4 dragon.txt --accel bvh --spp 16 --per-launch 4
    if [ -x ./render_scene_old ]; then
        bin=./render_scene_old
        one old-dragon-1spp dragon.txt --accel bvh
        one old-dragon-16spp dragon.txt --accel bvh --spp 16
        bin=./render_scene_new
    fi
    one dragon-v11 dragon.txt --accel bvh
    one dragon-v12 dragon12.txt --accel bvh
    one area-none area0.txt --accel bvh
    one area-point area1.txt --accel bvh
    one area-8x8 area64.txt --accel bvh
done
echo
echo "================ gpu-features-bench ($(nvidia-smi --query-gpu=name --format=csv,noheader | head -1), $(date -u +%Y-%m-%dT%H:%MZ)) ================"
python3 - "$log" <<'PY'
import sys, statistics as st
rows = {}
for line in open(sys.argv[1]):
    p = line.split()
    if p and p[0] == "row" and p[2] != "FAIL":
        rows.setdefault(p[1], []).append((float(p[2]), int(p[3]), int(p[4])))
med = {k: (st.median(x[0] for x in v), v[0][1], v[0][2]) for k, v in rows.items()}
print(f"{'case':14} {'kernel ms':>10} {'rays':>12} {'shadow':>12} {'rays/s':>10}")
for k, (ms, rays, sh) in med.items():
    print(f"{k:14} {ms:10.3f} {rays:12d} {sh:12d} {rays / ms * 1e3:10.3g}")
def ratio(a, b):
    return med[a][0] / med[b][0] if a in med and b in med else float("nan")
print(f"16 spp / 1 spp time: {ratio('dragon-16spp', 'dragon-1spp'):.2f}x (target <= 17)")
print(f"1.2 / 1.1 time (same file): {ratio('dragon-v12', 'dragon-v11'):.4f} (target within 2 %)")
if all(k in med for k in ("area-none", "area-point", "area-8x8")):
    base = med["area-none"][0]
    dp, da = med["area-point"][0] - base, med["area-8x8"][0] - base
    sp, sa = med["area-point"][2], med["area-8x8"][2]
    print(f"area light: shadow rays 8x8 / point = {sa / max(sp, 1):.2f} (64 expected); "
          f"time over no light: point {dp:.3f} ms, 8x8 {da:.3f} ms = {da / dp if dp > 0 else float('nan'):.1f}x point (target <= 64)")
PY
