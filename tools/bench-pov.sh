#!/usr/bin/env bash
# Our CPU renderer against POV-Ray 3.7 on this machine, on a scene both render: the same
# mesh, lights, objects and depth (bench/pov/scene_to_pov.py converts the scene file).
#   tools/bench-pov.sh BUILD_DIR [SCENE] [WxH] [RUNS]
# Prints each run's times and the medians; POV-Ray's own "Parse Time" and "Trace Time"
# against our --stats "read + accel" and "render".
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?build dir}
scene=${2:-scenes/bunny.txt}
size=${3:-800x600}
runs=${4:-5}
w=${size%x*} h=${size#*x}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 bench/pov/scene_to_pov.py "$scene" "$work/scene.pov"
threads=$(nproc)
med() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
: >"$work/ours" ; : >"$work/pov"
for i in $(seq "$runs"); do
  "$build/cli/gpurt" render "$scene" -o "$work/ours.png" --device cpu --size "$size" --stats --quiet >"$work/s.txt"
  read_ms=$(awk '/^read/ {print $2}' "$work/s.txt"); accel_ms=$(awk '/^accel/ {print $2}' "$work/s.txt")
  render_ms=$(awk '/^render/ {print $2}' "$work/s.txt"); rays=$(awk '/total/ {print $2}' "$work/s.txt")
  echo "$read_ms $accel_ms $render_ms $rays" >>"$work/ours"
  povray +I"$work/scene.pov" +O"$work/pov.png" +W"$w" +H"$h" -A +WT"$threads" -D File_Gamma=1.0 >"$work/p.txt" 2>&1
  parse=$(awk -F'[()]' '/Parse Time/ {print $2}' "$work/p.txt" | awk '{print $1*1000}')
  trace=$(awk -F'[()]' '/Trace Time/ {print $2}' "$work/p.txt" | awk '{print $1*1000}')
  echo "$parse $trace" >>"$work/pov"
done
echo "gpurt runs (read_ms accel_ms render_ms rays):"; cat "$work/ours"
echo "povray runs (parse_ms trace_ms):"; cat "$work/pov"
our_setup=$(awk '{print $1+$2}' "$work/ours" | med); our_render=$(awk '{print $3}' "$work/ours" | med)
pov_parse=$(awk '{print $1}' "$work/pov" | med); pov_trace=$(awk '{print $2}' "$work/pov" | med)
grep -E "^Rays:|Shadow Ray Tests|Reflected Rays|Refracted Rays" "$work/p.txt" || true
printf '%-28s %12s %12s\n' "" "setup_ms" "render_ms"
printf '%-28s %12.1f %12.1f\n' "gpurt cpu ($threads threads)" "$our_setup" "$our_render"
printf '%-28s %12.1f %12.1f\n' "POV-Ray 3.7 (+WT$threads)" "$pov_parse" "$pov_trace"
awk -v a="$pov_trace" -v b="$our_render" -v c="$pov_parse" -v d="$our_setup" \
  'BEGIN {printf "render speed-up %.2fx, end-to-end (setup+render) %.2fx\n", a/b, (a+c)/(b+d)}'
