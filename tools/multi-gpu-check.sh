#!/usr/bin/env bash
# Issue 6 on the device machine (docs/multi-gpu.md): `--devices` against `--device gpu`.
#
#   tools/multi-gpu-check.sh GPURT WORK [SUMMARY]
#
# For every scene of scenes/ that needs no mesh file, with --accel bvh and none, at 1920x1080:
# the whole-frame GPU image (--device gpu) and the tiled images of --devices 0, all, 0,0 and
# 0,0,0 (the multi-device path on one card) must be the same bytes. Needs only bash and cmp;
# one GPU suffices. Appends one line per scene to SUMMARY (else prints it); exit 1 on any
# difference or failure.
set -uo pipefail
gpurt=${1:?usage: multi-gpu-check.sh GPURT WORK [SUMMARY]}
work=${2:?usage: multi-gpu-check.sh GPURT WORK [SUMMARY]}
summary=${3:-/dev/stdout}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mkdir -p "$work"
status=0
render_ms() { awk '$1 == "render" {print $2; exit}' "$1"; }
for s in "$root"/scenes/*.txt; do
    name=$(basename "$s" .txt)
    grep -q '^<Mesh>' "$s" && { printf '%-34s %s\n' "multi-gpu $name" "skipped (mesh scene)" >>"$summary"; continue; }
    for accel in bvh none; do
        tag="$name-$accel"
        if ! "$gpurt" render "$s" -o "$work/$tag-whole.png" --device gpu --accel $accel --size 1920x1080 --stats \
            >"$work/$tag-whole.log" 2>&1; then
            printf '%-34s %s\n' "multi-gpu $tag" "FAILED --device gpu: $(tail -1 "$work/$tag-whole.log")" >>"$summary"
            status=1; continue
        fi
        line="whole $(render_ms "$work/$tag-whole.log") ms;"
        same=0 total=0
        for list in 0 all 0,0 0,0,0; do
            total=$((total + 1))
            log="$work/$tag-$list.log"
            if "$gpurt" render "$s" -o "$work/$tag-$list.png" --devices "$list" --accel $accel --size 1920x1080 \
                --stats >"$log" 2>&1 && cmp -s "$work/$tag-whole.png" "$work/$tag-$list.png"; then
                same=$((same + 1))
                line+=" $list $(render_ms "$log") ms"
            else
                line+=" $list DIFFERS/FAILED"
                status=1
            fi
        done
        printf '%-34s %s\n' "multi-gpu $tag" "$same/$total identical to --device gpu; $line" >>"$summary"
    done
done
exit $status
