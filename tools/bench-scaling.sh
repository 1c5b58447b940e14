#!/usr/bin/env bash
# Strong scaling of one frame over the GPUs of a host (issue 6, docs/multi-gpu.md).
#
#   tools/bench-scaling.sh [GPURT] [SCENE] [SIZE]
#       GPURT  default build/cli/gpurt     SCENE  default scenes/dragon.txt     SIZE  3840x2160
#   MESH_DIR=/path/to/meshes  where dragon_vrip.obj is, when not at the scene's own relative
#                             path (../../shared/meshes): a copy of the scene points there
#   RUNS=5                    timed runs per row (after one warm-up); the median is reported
#
# Rows: --device gpu (the whole-frame kernel, for reference), then --devices 0, 0,1,
# 0,1,2,3, 0..7 and all, as far as the machine has GPUs. Time is gpurt's "render" stage from
# --stats (scene upload, every tile, copies back; the BVH build is not in it). Efficiency
# = T(1 GPU) / (n · T(n GPUs)) against the --devices 0 row. Every image must equal the
# --device gpu image byte for byte. Prints a Markdown table for docs/performance.md.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
gpurt=${1:-$root/build/cli/gpurt}
scene=${2:-$root/scenes/dragon.txt}
size=${3:-3840x2160}
runs=${RUNS:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

if [[ -n ${MESH_DIR:-} ]]; then
    sed "s|^file: .*/\([^/]*\.obj\)$|file: $MESH_DIR/\1|" "$scene" >"$work/scene.txt"
    scene=$work/scene.txt
fi
ngpu=$(nvidia-smi -L 2>/dev/null | grep -c '^GPU ' || true)
[[ $ngpu -ge 1 ]] || { echo "bench-scaling: no GPU" >&2; exit 1; }
card=$(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)

median_ms() {  # median_ms ARGS...: median render ms of $runs runs after a warm-up
    local i t=()
    "$gpurt" render "$scene" -o "$work/img.png" --size "$size" --quiet "$@" >/dev/null
    for ((i = 0; i < runs; i++)); do
        t+=("$("$gpurt" render "$scene" -o "$work/img.png" --size "$size" --quiet --stats "$@" |
            awk '$1 == "render" {print $2; exit}')")
    done
    printf '%s\n' "${t[@]}" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'
}

echo "scene $(basename "$scene") at $size, $runs runs (median), $ngpu x $card, $(date -u +%Y-%m-%d)"
t_whole=$(median_ms --device gpu)
cp "$work/img.png" "$work/whole.png"
echo
echo "| devices | GPUs | render ms | speed-up | efficiency | image = --device gpu |"
echo "|---|---:|---:|---:|---:|---|"
echo "| --device gpu (whole frame) | 1 | $t_whole | | | reference |"
lists=("0")
[[ $ngpu -ge 2 ]] && lists+=("0,1")
[[ $ngpu -ge 4 ]] && lists+=("0,1,2,3")
[[ $ngpu -ge 8 ]] && lists+=("0,1,2,3,4,5,6,7")
[[ $ngpu -ne 1 && $ngpu -ne 2 && $ngpu -ne 4 && $ngpu -ne 8 ]] && lists+=("all")
t1=""
for list in "${lists[@]}"; do
    n=$(awk -F, '{print NF}' <<<"$list")
    [[ $list == all ]] && n=$ngpu
    t=$(median_ms --devices "$list")
    same=no
    cmp -s "$work/img.png" "$work/whole.png" && same=yes
    [[ -z $t1 ]] && t1=$t
    read -r speedup eff < <(awk -v a="$t1" -v b="$t" -v n="$n" 'BEGIN {printf "%.2f %.0f%%\n", a / b, 100 * a / (n * b)}')
    echo "| --devices $list | $n | $t | $speedup | $eff | $same |"
done
