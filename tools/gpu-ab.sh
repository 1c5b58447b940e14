#!/usr/bin/env bash
# Old build against new in one device call, for the benchmarks of the primitives (issue 15,
# bench/primitive_rays.cu) and of the GPU builder (issue 16, bench/gpu_build.cu), alternating
# old and new twice; then the new build's GPU tests (a gtest filter, default all). A short
# check between two full suites (tools/gpu-batch.sh), when a change is about speed.
#   here:   tools/gpu-ab.sh pack OLD_BUILD_DIR NEW_BUILD_DIR   (stages .carry/ab, gzipped)
#   there:  tools/gpu-ab.sh run [GTEST_FILTER]                 (carry [".carry/ab"])
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
AB="$ROOT/.carry/ab"
if [ "${1:-}" = pack ]; then
    set -e
    old=${2:?old build dir} new=${3:?new build dir}
    rm -rf "$AB" && mkdir -p "$AB"
    for b in gpurt_primitive_rays gpurt_gpu_build; do
        cp "$old/bench/$b" "$AB/old_$b"
        cp "$new/bench/$b" "$AB/new_$b"
    done
    cp "$new/tests/gpu/gpurt_gpu_tests" "$AB/"
    strip "$AB"/*
    for lib in $(ldd "$AB"/* | awk '/=>/ {print $3}' | sort -u); do
        case "$(basename "$lib")" in
            libc.so* | libm.so* | libstdc++.so* | libgcc_s.so* | libpthread.so* | libdl.so* | librt.so* | ld-linux*) ;;
            *) cp "$lib" "$AB/" ;;
        esac
    done
    mesh="$ROOT/../shared/meshes/dragon_vrip.obj"
    [ -f "$mesh" ] || mesh=$(find "$ROOT/../shared/meshes" -name 'dragon*.obj' | head -1)
    cp "$mesh" "$AB/dragon_vrip.obj"
    gzip -6 "$AB"/*
    du -sh "$AB"
    exit 0
fi
cd "$AB" || exit 1
for g in *.gz; do gunzip -f "$g"; done
chmod +x old_* new_* gpurt_gpu_tests
export LD_LIBRARY_PATH="$AB"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
for round in 1 2; do
    for v in old new; do
        echo "==== prims $v (round $round)"
        timeout 120 "./${v}_gpurt_primitive_rays" --count 100000 --segments 16 --rays 4000000 --runs 15 | tail -4
    done
done
for round in 1 2; do
    for v in old new; do
        echo "==== gpu build $v, dragon (round $round)"
        timeout 120 "./${v}_gpurt_gpu_build" dragon_vrip.obj --runs 20 | head -14
    done
done
echo "==== GPU tests"
(cd "$ROOT" && GPURT_SOURCE_DIR="$ROOT" timeout 300 "$AB/gpurt_gpu_tests" --gtest_filter="${2:-*}" 2>&1 | grep -E "^\[  (FAILED|PASSED) |^\[==========\]|TRIANGLE|Failure|error" | head -40)
