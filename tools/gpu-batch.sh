#!/usr/bin/env bash
# One device call for a whole session's GPU checks (carry [".carry/gpu", ".carry/cmp"]):
# the GPU suite without `gpurt bench` (tests, CPU = GPU per scene, sanitizer), issue 12's
# feature benchmarks, the command-to-image wall time of the dragon (issue 16), and the old
# build against the new. Each part has its own time limit, so a slow one cannot starve the
# rest; logs go to $OUT, the tables last.
# With .carry/cpu (staged by `pack`) it also runs the CPU paths on the device machine's cores:
# bench/cpu_rays (binary, wide and Embree on the mesh-rays workload, 16 threads; issue 16) and
# bench/load_gltf (the dragon as OBJ and as glb; issue 14).
#   here:   [tools/gpu-batch.sh stage-old OLD_BUILD_DIR]  (optional, after gpu-suite.sh build: an older
#           build's primitive and GPU-build benchmarks, run beside this build's)
#           tools/gpu-batch.sh pack CPU_BUILD_DIR   (after gpu-suite.sh build and gpu-compare.sh pack:
#           stages .carry/cpu and gzips the big binaries so that all fits the 64 MiB carry)
#   there:  [SUITE_FLAGS=--no-sanitize] tools/gpu-batch.sh [SUITE_S FEATURES_S E2E_S COMPARE_S CPU_S PRIMS_S GBUILD_S WIDE_S]
#           (COMPARE_S, CPU_S, PRIMS_S, GBUILD_S or WIDE_S 0 or absent: that part left out; PRIMS_S runs
#           .carry/gpu/bin/gpurt_primitive_rays, GBUILD_S .carry/gpu/bin/gpurt_gpu_build, WIDE_S
#           .carry/gpu/bin/gpurt_wide_rays where staged; GBUILD_SWEEP=0 leaves the treelet sweep out of
#           the gbuild part, GBUILD_SWEEP="P:L:M:X,..." sets it; the part also times each kernel of one
#           build with Nsight Compute)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "${1:-}" = stage-old ]; then  # an older build's primitive and GPU-build benchmarks, run beside this build's
    old=${2:?old build dir}
    for b in gpurt_primitive_rays gpurt_gpu_build; do
        [ -f "$old/bench/$b" ] && cp "$old/bench/$b" "$ROOT/.carry/gpu/bin/old_$b" && strip "$ROOT/.carry/gpu/bin/old_$b"
    done
    # The older CLI for the e2e part's side by side.
    [ -f "$old/cli/gpurt" ] && cp "$old/cli/gpurt" "$ROOT/.carry/gpu/bin/gpurt_old" && strip "$ROOT/.carry/gpu/bin/gpurt_old"
    exit 0
fi
if [ "${1:-}" = pack ]; then
    set -e
    build=${2:?CPU build dir}
    rm -rf "$ROOT/.carry/cpu"
    mkdir -p "$ROOT/.carry/cpu"
    cp "$build/bench/gpurt_cpu_rays" "$build/bench/gpurt_load_gltf" "$ROOT/.carry/cpu/"
    strip "$ROOT/.carry/cpu/"gpurt_*
    for lib in $(ldd "$ROOT/.carry/cpu/"gpurt_* | awk '/=>/ {print $3}' | sort -u); do
        case "$(basename "$lib")" in
            libc.so*|libm.so*|libstdc++.so*|libgcc_s.so*|libpthread.so*|libdl.so*|librt.so*|ld-linux*) ;;
            *)  # those .carry/gpu/lib has already stay there
                [ -f "$ROOT/.carry/gpu/lib/$(basename "$lib")" ] && continue
                echo "staging $lib"; gzip -6 -c "$lib" >"$ROOT/.carry/cpu/$(basename "$lib").gz" ;;
        esac
    done
    # The big binaries travel gzipped (unpacked there, below).
    for g in "$ROOT"/.carry/gpu/bin/* "$ROOT"/.carry/gpu/lib/libOpenEXR* "$ROOT"/.carry/cmp/render_scene_*; do
        case "$g" in *.gz) continue ;; esac
        if [ -f "$g" ]; then gzip -6 -f "$g"; fi
    done
    du -sh "$ROOT"/.carry/*
    du -sch "$ROOT"/.carry/cpu "$ROOT"/.carry/gpu "$ROOT"/.carry/cmp | tail -1
    exit 0
fi
for g in "$ROOT"/.carry/gpu/bin/*.gz "$ROOT"/.carry/gpu/lib/*.gz "$ROOT"/.carry/cmp/render_scene_*.gz; do
    [ -f "$g" ] || continue
    [ -f "${g%.gz}" ] || { gunzip -k "$g" && chmod +x "${g%.gz}"; }
done
OUT=${OUT:-/tmp/gpu-batch}
mkdir -p "$OUT"
start=$(date +%s)
part() {  # name, seconds, command... (a program, or a function of this script)
    local name=$1 limit=$2
    shift 2
    if declare -F "$1" >/dev/null; then  # timeout runs programs only: the function goes to a new bash
        timeout "$limit" bash -c "ROOT=$(printf '%q' "$ROOT"); $(declare -f "$1"); $(printf '%q ' "$@")" >"$OUT/$name.log" 2>&1
    else
        timeout "$limit" "$@" >"$OUT/$name.log" 2>&1
    fi
    echo "part $name: rc $? at $(($(date +%s) - start)) s" | tee -a "$OUT/parts.txt"
}
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
# shellcheck disable=SC2086
[ "${1:-300}" -gt 0 ] && part suite "${1:-300}" env OUT="$OUT/suite" "$ROOT/tools/gpu-suite.sh" run --no-bench ${SUITE_FLAGS:-}
# The suite's summary as far as it got, should its time limit have stopped it.
cp /tmp/gpu-suite/summary.txt "$OUT/suite-summary.txt" 2>/dev/null
(cd /tmp/gpu-suite 2>/dev/null && tar czf "$OUT/suite-logs.tar.gz" --exclude='*.o' --exclude='*.png' . 2>/dev/null)
[ "${2:-120}" -gt 0 ] && part features "${2:-120}" "$ROOT/tools/gpu-features-bench.sh" 3
e2e() {  # the dragon from the command to the closed PNG, three times each way (the first reads a cold file)
    cd "$ROOT/.carry/cmp" || return 1
    [ -f dragon_vrip.obj ] || gunzip -k dragon_vrip.obj.gz
    local i s e rc build bin
    # With an older CLI staged as .carry/gpu/bin/gpurt_old (gpu-batch.sh stage-old), the two
    # alternate, run for run ("old" lines), so that a change is measured side by side.
    local bins=gpurt
    [ -x "$ROOT/.carry/gpu/bin/gpurt_old" ] && bins="gpurt gpurt_old"
    for build in gpu cpu; do
        for i in 1 2 3 4 5; do
            for bin in $bins; do
                [ "$build" = cpu ] && [ "$bin" = gpurt_old ] && continue
                s=$(date +%s%N)
                LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib" "$ROOT/.carry/gpu/bin/$bin" render dragon.txt -o /tmp/e2e.png --stats \
                    --build $build >/tmp/e2e-stats-$build-$bin.txt 2>&1
                rc=$?
                e=$(date +%s%N)
                echo "e2e $bin --build $build run $i: $(((e - s) / 1000000)) ms wall, rc $rc, $(stat -c %s /tmp/e2e.png) bytes"
            done
        done
        for bin in $bins; do
            [ -f /tmp/e2e-stats-$build-$bin.txt ] && { echo "-- $bin --build $build:"; cat /tmp/e2e-stats-$build-$bin.txt; }
        done
    done
    # The bare model (quick look): the command a user types first.
    for i in 1 2; do
        s=$(date +%s%N)
        LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib" "$ROOT/.carry/gpu/bin/gpurt" render dragon_vrip.obj -o /tmp/e2e-q.png --stats >/tmp/e2e-q.txt 2>&1
        rc=$?
        e=$(date +%s%N)
        echo "e2e quick look run $i: $(((e - s) / 1000000)) ms wall, rc $rc"
    done
    cat /tmp/e2e-q.txt
    # The fixed costs: the process alone (--help touches no GPU), and with the CUDA driver's
    # start (--version asks whether a GPU is usable).
    local what
    for what in --help --version; do
        for i in 1 2 3; do
            s=$(date +%s%N)
            LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib" "$ROOT/.carry/gpu/bin/gpurt" $what >/dev/null 2>&1
            e=$(date +%s%N)
            echo "gpurt $what run $i: $(((e - s) / 1000000)) ms wall"
        done
    done
    nproc
}
[ "${3:-60}" -gt 0 ] && part e2e "${3:-60}" e2e
[ "${4:-0}" -gt 0 ] && part compare "$4" "$ROOT/tools/gpu-compare.sh" run 3
cpu() {  # the CPU paths on this machine's cores (issue 16's SIMD target, issue 14's load target)
    local c="$ROOT/.carry/cpu" f
    cd "$c" || return 1
    for f in *.gz; do [ -f "${f%.gz}" ] || gunzip -k "$f"; done
    [ -f "$ROOT/.carry/cmp/dragon_vrip.obj" ] || (cd "$ROOT/.carry/cmp" && gunzip -k dragon_vrip.obj.gz)
    export LD_LIBRARY_PATH="$c:$ROOT/.carry/gpu/lib"
    nproc
    # An older build's benchmark copied in as gpurt_cpu_rays_old (after pack) runs beside, alternated.
    local m b
    for m in "$ROOT/scenes/meshes/stanford-bunny.obj" "$ROOT/.carry/cmp/dragon_vrip.obj"; do
        for b in gpurt_cpu_rays gpurt_cpu_rays_old gpurt_cpu_rays gpurt_cpu_rays_old; do
            [ -x "./$b" ] || continue
            echo "== $b $(basename "$m")"; "./$b" "$m" --threads 16 --frames 5
        done
    done
    if [ -x ./gpurt_load_gltf ]; then
        ./gpurt_load_gltf "$ROOT/.carry/cmp/dragon_vrip.obj" 5
        ./gpurt_load_gltf "$ROOT/.carry/cmp/dragon_vrip.obj" 3 --copies 2
    fi
}
[ "${5:-0}" -gt 0 ] && part cpu "$5" cpu
prims() {  # issue 15: 10^5 mixed primitives against the same scene tessellated (bench/primitive_rays.cu)
    local b="$ROOT/.carry/gpu/bin" k
    export LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib"
    if [ -x "$b/old_gpurt_primitive_rays" ]; then  # an older build staged beside (tools/gpu-batch.sh stage-old)
        echo "== old build"; "$b/old_gpurt_primitive_rays" --count 100000 --segments 16 --rays 4000000 --runs 15
    fi
    echo "== this build"; "$b/gpurt_primitive_rays" --count 100000 --segments 16 --rays 4000000 --runs 15
    for k in box cylinder cone disc torus; do
        echo "== this build, $k only"; "$b/gpurt_primitive_rays" --count 100000 --segments 16 --rays 2000000 --runs 7 --kinds $k | tail -3
    done
    # Nsight Compute on the two closest-hit kernels (1 + 3 warm-up launches each: the primitives'
    # shape kernel is launch 0, the triangles' shape-free one launch 4).
    local skip
    for skip in 0 4; do
        echo "== ncu, closest_hit_kernel launch $skip"
        ncu --clock-control none -k regex:closest_hit_kernel --launch-skip $skip --launch-count 1 \
            --section LaunchStats --section Occupancy --section WarpStateStats --section SchedulerStats \
            --metrics smsp__thread_inst_executed_per_inst_executed.ratio,smsp__inst_executed.sum,dram__bytes_read.sum,lts__t_bytes.sum \
            "$b/gpurt_primitive_rays" --count 100000 --segments 16 --rays 1000000 --runs 1 2>&1 |
            grep -E "closest_hit|Registers Per|Achieved Occupancy|Theoretical Occupancy|Warp Cycles Per Issued|Issued Warp|thread_inst_executed_per|inst_executed.sum|dram__bytes|lts__t_bytes|Duration|Local|Stall|No Eligible"
    done
}
[ "${6:-0}" -gt 0 ] && [ -x "$ROOT/.carry/gpu/bin/gpurt_primitive_rays" ] && part prims "$6" prims
gbuild() {  # issue 16: the BVH built on the GPU (bench/gpu_build.cu) for the bunny and the dragon
    [ -f "$ROOT/.carry/cmp/dragon_vrip.obj" ] || (cd "$ROOT/.carry/cmp" && gunzip -k dragon_vrip.obj.gz)
    export LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib"
    # The treelet settings (passes:leaves:least primitives:max leaf) built and traced beside the
    # host tree; GBUILD_SWEEP=0 leaves them out, GBUILD_SWEEP="P:L:M:X,..." replaces the list.
    local sweep="${GBUILD_SWEEP:-0:7:8:8,1:7:8:8,2:7:8:8,3:7:8:8,1:7:32:8,2:7:32:8,1:5:8:8,2:7:8:1,0:7:8:1}"
    local sw=(--treelet-sweep "$sweep"); [ "$sweep" = 0 ] && sw=()
    "$ROOT/.carry/gpu/bin/gpurt_gpu_build" "$ROOT/scenes/meshes/stanford-bunny.obj" --runs 20 "${sw[@]}"
    if [ -x "$ROOT/.carry/gpu/bin/old_gpurt_gpu_build" ]; then
        echo "== old build"; "$ROOT/.carry/gpu/bin/old_gpurt_gpu_build" "$ROOT/.carry/cmp/dragon_vrip.obj" --runs 20 | head -5
        echo "== this build"
    fi
    "$ROOT/.carry/gpu/bin/gpurt_gpu_build" "$ROOT/.carry/cmp/dragon_vrip.obj" --runs 20 "${sw[@]}"
    # Each kernel of the dragon's first build timed alone by Nsight Compute, summed by name (the
    # launches up to the second build's first kernel), with two treelet passes (GBUILD_NCU_TREELETS).
    echo "== ncu, the kernels of one build, treelets ${GBUILD_NCU_TREELETS:-2:7:8}"
    ncu --clock-control none --metrics gpu__time_duration.sum --launch-count 120 \
        "$ROOT/.carry/gpu/bin/gpurt_gpu_build" "$ROOT/.carry/cmp/dragon_vrip.obj" --runs 1 \
        --treelets "${GBUILD_NCU_TREELETS:-2:7:8}" 2>/dev/null | awk '
        / Context [0-9]+, Stream/ { name = $1 == "void" ? $2 : $1; sub(/[<(].*/, "", name); sub(/.*::/, "", name)
                                    if (name == "ploc_boxes_kernel" && ++builds == 2) exit }
        /gpu__time_duration.sum/ { v = $NF; u = $(NF-1); if (u == "nsecond") v /= 1000; if (u == "msecond") v *= 1000
                                   us[name] += v; n[name]++; total += v }
        END { for (k in us) printf "  %-40s %4d launches %9.1f us\n", k, n[k], us[k]; printf "  total %.1f us (builds seen %d)\n", total, builds }'
}
[ "${7:-0}" -gt 0 ] && [ -x "$ROOT/.carry/gpu/bin/gpurt_gpu_build" ] && part gbuild "$7" gbuild
wide() {  # issue 16, part 2: the binary walks and the wide tree per ray kind (bench/wide_rays.cu)
    [ -f "$ROOT/.carry/cmp/dragon_vrip.obj" ] || (cd "$ROOT/.carry/cmp" && gunzip -k dragon_vrip.obj.gz)
    export LD_LIBRARY_PATH="$ROOT/.carry/gpu/lib"
    "$ROOT/.carry/gpu/bin/gpurt_wide_rays" "$ROOT/scenes/meshes/stanford-bunny.obj" --runs 20
    "$ROOT/.carry/gpu/bin/gpurt_wide_rays" "$ROOT/.carry/cmp/dragon_vrip.obj" --runs 20
    # Nsight Compute on the dragon's reflection rays: the walk before (its 4th launch) and the
    # library's kernel (its first, a warm-up launch: the same work).
    ncu --clock-control none -k regex:'binary_kernel|closest_hit_kernel' --launch-skip 3 --launch-count 2 \
        --section LaunchStats --section Occupancy --section WarpStateStats --section SchedulerStats \
        --metrics smsp__inst_executed.sum,gpu__time_duration.sum \
        "$ROOT/.carry/gpu/bin/gpurt_wide_rays" "$ROOT/.carry/cmp/dragon_vrip.obj" --runs 1 --quick --kind reflection 2>&1 |
        grep -E "binary_kernel|closest_hit_kernel|Registers Per|Achieved Occupancy|Warp Cycles Per Issued|Issued Warp|Active Threads Per Warp|inst_executed.sum|gpu__time_duration"
}
[ "${8:-0}" -gt 0 ] && [ -x "$ROOT/.carry/gpu/bin/gpurt_wide_rays" ] && part wide "$8" wide
echo "==== suite summary"; cat "$OUT/suite-summary.txt"
echo "==== features"; tail -12 "$OUT/features.log"
echo "==== e2e"; cat "$OUT/e2e.log"
echo "==== compare"; tail -12 "$OUT/compare.log"
echo "==== cpu"; grep -v "^\s*$" "$OUT/cpu.log" 2>/dev/null | tail -40
echo "==== prims"; grep -E "^==|ratio|ns/ray|Registers|Occupancy|Warp Cycles|thread_inst|inst_executed.sum|Issued" "$OUT/prims.log" 2>/dev/null
echo "==== gpu build"; cat "$OUT/gbuild.log" 2>/dev/null
echo "==== wide"; cat "$OUT/wide.log" 2>/dev/null
echo "==== parts"; cat "$OUT/parts.txt"
