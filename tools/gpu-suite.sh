#!/usr/bin/env bash
# The GPU suite (issue 3): one script for both sides.
#
#   [SKIP_PTXAS=1] tools/gpu-suite.sh build
#                                       here (nvcc 13, GLM, gtest): Release build for sm_90 into
#                                       build-gpu/, the embedding example against an installed
#                                       gpurt, and the binaries staged into .carry/gpu/ (checked
#                                       with ldd; non-system libraries are staged beside them)
#   tools/gpu-suite.sh run [FLAGS]      on the device machine, from the repository root, with
#                                       .carry/gpu carried: GPU tests, the CLI on --device gpu
#                                       against --device cpu for every scene, error paths,
#                                       compute-sanitizer, `gpurt bench`, the example, ncu;
#                                       logs to $OUT (or ./gpu-suite-out), a summary table LAST.
#
# run FLAGS:  --no-sanitize      skip compute-sanitizer memcheck
#             --sanitize-all     also racecheck, initcheck and synccheck (issue 5)
#             --no-bench         skip `gpurt bench`;  BENCH_ARGS="..." replaces its default options
#             --ncu              profile the 111-object, 5-light, depth-4 frame with Nsight Compute
#             --quick            fewer bench rows and no CPU bench beyond Table 6.3
# The device machine has no GLM and no network, so nothing is compiled there.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
STAGE="$ROOT/.carry/gpu"

build() {
    set -e
    cd "$ROOT"
    local bdir="$ROOT/build-gpu"
    cmake -S . -B "$bdir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 -DGPURT_ENABLE_CUDA=ON \
        -DGPURT_ENABLE_MPI=OFF >/dev/null  # the device machine has no mpirun; MPI is tested in CI
    cmake --build "$bdir" -j2 --target gpurt_cli gpurt_gpu_tests gpurt_primitive_rays gpurt_gpu_build gpurt_wide_rays \
        gpurt_render_scene
    cmake --install "$bdir" --prefix "$bdir/install" >/dev/null
    cmake -S examples -B "$bdir/examples" -G Ninja -DCMAKE_PREFIX_PATH="$bdir/install" >/dev/null
    cmake --build "$bdir/examples"
    # Resource use of the render kernels as ptxas reports it (docs/gpu.md); SKIP_PTXAS=1 keeps
    # the last one (the probe compiles gpu_backend.cu once more: about 10 minutes on 2 cores).
    if [ "${SKIP_PTXAS:-0}" != 1 ] || [ ! -f "$bdir/ptxas.txt" ]; then
        nvcc -std=c++17 -O3 -arch=sm_90 -Iinclude -Icli --expt-relaxed-constexpr -diag-suppress=20012 \
            -Xptxas -v -c cli/gpu_backend.cu -o "$bdir/ptxas-probe.o" 2>"$bdir/ptxas.txt"
    fi
    rm -rf "$STAGE"
    mkdir -p "$STAGE/bin" "$STAGE/lib"
    cp "$bdir/cli/gpurt" "$bdir/tests/gpu/gpurt_gpu_tests" "$bdir/examples/depth_image" "$STAGE/bin/"
    # The benchmarks tools/gpu-batch.sh runs (issue 15's primitives, issue 16's GPU build and wide nodes).
    cp "$bdir/bench/gpurt_primitive_rays" "$bdir/bench/gpurt_gpu_build" "$bdir/bench/gpurt_wide_rays" "$STAGE/bin/"
    cp "$bdir/ptxas.txt" "$STAGE/"
    strip "$STAGE"/bin/*
    # Shared libraries beyond glibc/libstdc++/libgcc travel with the binaries.
    local lib
    for lib in $(ldd "$STAGE"/bin/* | awk '/=>/ {print $3}' | sort -u); do
        case "$(basename "$lib")" in
            libc.so*|libm.so*|libstdc++.so*|libgcc_s.so*|libpthread.so*|libdl.so*|librt.so*|ld-linux*) ;;
            *) echo "staging non-system library $lib"; cp -L "$lib" "$STAGE/lib/" ;;
        esac
    done
    echo "--- ldd of the staged binaries (with the staged lib/ on the path)"
    LD_LIBRARY_PATH="$STAGE/lib" ldd "$STAGE"/bin/* | grep -v "^\s*linux-vdso"
    if LD_LIBRARY_PATH="$STAGE/lib" ldd "$STAGE"/bin/* | grep -q "not found"; then
        echo "gpu-suite: a staged binary misses a library" >&2
        exit 1
    fi
    du -sh "$STAGE"
    python3 - "$STAGE/ptxas.txt" <<'PY' | tee "$STAGE/ptxas-table.md"
import re, sys
txt = open(sys.argv[1]).read()
pat = (r"Compiling entry function '_ZN5gpurt4cuda6detail\d+(render_kernel(?:_persistent)?)ILi(\d+)ELi(\d+)ELb(\d)E[^\n]*\n"
       r"[^\n]*\n\s*(\d+) bytes stack frame, (\d+) bytes spill stores, (\d+) bytes spill loads\nptxas info\s*: Used (\d+) registers")
print("| kernel | stack capacity | min blocks | BVH path | registers | stack frame | spill stores / loads |")
print("|---|---|---|---|---|---|---|")
for e in sorted(re.findall(pat, txt), key=lambda e: (e[3], e[0], int(e[2]), int(e[1]))):
    print(f"| {e[0]} | {e[1]} | {e[2] if e[2] != '1' else '-'} | {'yes' if e[3] == '1' else 'no'} | {e[7]} | {e[4]} B | {e[5]} / {e[6]} B |")
PY
    echo "gpu-suite build: staged in .carry/gpu; on the device: tools/gpu-suite.sh run  (carry: [\".carry/gpu\"])"
}

# ---- the device side --------------------------------------------------------------------

png_diff() {  # png_diff A.png B.png -> "pixels exact within1 maxdiff" (stdlib-only PNG reader)
    python3 - "$1" "$2" <<'PY'
import struct, sys, zlib
def read_png(path):
    data = open(path, 'rb').read()
    assert data[:8] == b'\x89PNG\r\n\x1a\n', path
    pos, idat, w = 8, b'', None
    while pos < len(data):
        n, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            w, h, depth, ctype = struct.unpack('>IIBB', body[:10])
            assert depth == 8 and ctype in (2, 6), '8-bit RGB(A) only'
            bpp = 3 if ctype == 2 else 4
        elif kind == b'IDAT':
            idat += body
        pos += 12 + n
    raw, stride = zlib.decompress(idat), w * bpp
    out, prev, i = bytearray(), bytearray(stride), 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        for x in range(w): out += line[x * bpp:x * bpp + 3]
        prev = line
    return w, h, out
wa, ha, a = read_png(sys.argv[1]); wb, hb, b = read_png(sys.argv[2])
if (wa, ha) != (wb, hb): print(0, 0, 0, 255); sys.exit()
exact = within = worst = 0
for k in range(0, len(a), 3):
    m = max(abs(a[k] - b[k]), abs(a[k + 1] - b[k + 1]), abs(a[k + 2] - b[k + 2]))
    exact += m == 0; within += m <= 1; worst = max(worst, m)
print(wa * ha, exact, within, worst)
PY
}

run_suite() {
    local sanitize=1 sanitize_all=0 bench=1 ncu=0 quick=0
    while [ $# -gt 0 ]; do
        case "$1" in
            --no-sanitize) sanitize=0 ;;
            --sanitize-all) sanitize_all=1 ;;
            --no-bench) bench=0 ;;
            --ncu) ncu=1 ;;
            --quick) quick=1 ;;
            *) echo "gpu-suite run: unknown flag $1" >&2; exit 2 ;;
        esac
        shift
    done
    cd "$ROOT"
    out="${OUT:-$ROOT/gpu-suite-out}"  # globals: the EXIT trap reads them
    work=/tmp/gpu-suite
    rm -rf "$work"; mkdir -p "$work" "$out"
    export LD_LIBRARY_PATH="$STAGE/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    export GPURT_SOURCE_DIR="$ROOT"
    bin="$STAGE/bin"
    summary="$work/summary.txt"
    : >"$summary"
    row() { printf '%-34s %s\n' "$1" "$2" >>"$summary"; }
    finish() {
        (cd "$work" && tar czf "$out/gpu-suite-logs.tar.gz" --exclude='*.o' . 2>/dev/null)
        cp "$summary" "$out/summary.txt" 2>/dev/null
        echo
        echo "================ gpu-suite summary ($(date -u +%Y-%m-%dT%H:%MZ)) ================"
        cat "$summary"
    }
    trap finish EXIT

    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm --format=csv,noheader >"$work/gpu.txt" 2>&1
    row "card" "$(head -1 "$work/gpu.txt")"
    row "host" "$(nproc) cores, $(uname -r)"

    echo "=== 1. GPU tests"
    timeout 300 "$bin/gpurt_gpu_tests" --gtest_output=xml:"$work/gpu-tests.xml" >"$work/gpu-tests.log" 2>&1
    local rc=$?
    grep -E "^IMAGE" "$work/gpu-tests.log" | tee "$work/images.txt"
    grep -E "^\[  (FAILED|PASSED|SKIPPED) " "$work/gpu-tests.log" | tail -20
    local tests pass fail skip
    tests=$(grep -c "^\[ RUN      \]" "$work/gpu-tests.log")
    pass=$(grep -c "^\[       OK \]" "$work/gpu-tests.log")
    fail=$(grep -c "^\[  FAILED  \] .*(" "$work/gpu-tests.log")
    skip=$(grep -c "^\[  SKIPPED \] .*(" "$work/gpu-tests.log")
    row "gpu tests" "rc $rc: $tests run, $pass passed, $fail failed, $skip skipped"
    awk '/^IMAGE/ && /pixels/ {gsub(/\(/, "", $9); printf "  %-32s %s px, %s exact, %s %% within 1/255, max %s\n", $2, $4, $6, $9, $12}' \
        "$work/images.txt" >>"$summary"
    grep -h "^TRIANGLE" "$work/gpu-tests.log" | sed 's/^/  /' >>"$summary"
    grep -E "^\[  FAILED  \] .*\(" "$work/gpu-tests.log" | sed 's/^/  /' >>"$summary"

    echo "=== 2. CLI: --device gpu against --device cpu"
    # The dragon travels in .carry/cmp (tools/gpu-compare.sh pack), not in scenes/meshes.
    if [ ! -e scenes/meshes/dragon_vrip.obj ] && [ -f .carry/cmp/dragon_vrip.obj.gz ]; then
        [ -f .carry/cmp/dragon_vrip.obj ] || gunzip -k .carry/cmp/dragon_vrip.obj.gz
        ln -s "$ROOT/.carry/cmp/dragon_vrip.obj" scenes/meshes/dragon_vrip.obj
    fi
    local s name accel
    for s in scenes/*.txt; do
        name=$(basename "$s" .txt)
        # Meshes only through the BVH (brute force over 10^5 triangles on the CPU takes hours);
        # the showpiece smaller and at 4 samples (the full frame is ~10^9 rays for the CPU).
        local accels="bvh none" extra=""
        grep -q "^<Mesh>" "$s" && accels="bvh"
        [ "$name" = showpiece ] && extra="--size 480x360 --spp 4"
        for accel in $accels; do
            local tag="$name-$accel"
            # shellcheck disable=SC2086
            if ! "$bin/gpurt" render "$s" -o "$work/$tag-gpu.png" --device gpu --accel $accel --stats $extra >"$work/$tag-gpu.log" 2>&1; then
                if grep -q "\.obj" "$work/$tag-gpu.log"; then row "cli $name" "skipped (mesh file absent)"; break; fi
                row "cli $tag" "GPU RENDER FAILED: $(tail -1 "$work/$tag-gpu.log")"; continue
            fi
            # shellcheck disable=SC2086
            "$bin/gpurt" render "$s" -o "$work/$tag-cpu.png" --device cpu --accel $accel --stats $extra >"$work/$tag-cpu.log" 2>&1 ||
                { row "cli $tag" "CPU RENDER FAILED"; continue; }
            read -r px ex w1 mx < <(png_diff "$work/$tag-gpu.png" "$work/$tag-cpu.png")
            local pct gpu_t cpu_t gr cr
            pct=$(python3 -c "print(f'{100*$w1/max($px,1):.4f}')")
            gpu_t=$(grep -m1 -E "^render" "$work/$tag-gpu.log" | tr -s ' ' | cut -c1-40)
            cpu_t=$(grep -m1 -E "^render" "$work/$tag-cpu.log" | tr -s ' ' | cut -c1-40)
            gr=$(awk '$1 == "total" || $2 == "total" {print $NF; exit}' "$work/$tag-gpu.log")
            cr=$(awk '$1 == "total" || $2 == "total" {print $NF; exit}' "$work/$tag-cpu.log")
            row "cli $tag" "$px px: $ex exact, $w1 within 1/255 ($pct %), max $mx; rays gpu $gr cpu $cr; gpu [$gpu_t] cpu [$cpu_t]"
        done
    done

    echo "=== 2b. --devices (issue 6): the multi-device path on this machine's GPU(s)"
    tools/multi-gpu-check.sh "$bin/gpurt" "$work/multi" "$summary" >"$work/multi.log" 2>&1
    row "multi-gpu check" "exit $?: $(tail -1 "$work/multi.log")"

    echo "=== 3. error paths"
    CUDA_VISIBLE_DEVICES="" "$bin/gpurt" render scenes/whitted.txt -o "$work/none.png" --device gpu >"$work/err-gpu.log" 2>&1
    row "no device, --device gpu" "exit $? : $(head -1 "$work/err-gpu.log")"
    CUDA_VISIBLE_DEVICES="" "$bin/gpurt" render scenes/whitted.txt -o "$work/auto.png" --device auto --size 160x120 >"$work/err-auto.log" 2>&1
    row "no device, --device auto" "exit $? : $(head -1 "$work/err-auto.log")"

    if [ $sanitize = 1 ]; then
        echo "=== 4. compute-sanitizer"
        local tool tools="memcheck"
        [ $sanitize_all = 1 ] && tools="memcheck racecheck initcheck synccheck"
        for tool in $tools; do
            timeout 240 compute-sanitizer --tool "$tool" --error-exitcode 99 "$bin/gpurt_gpu_tests" \
                --gtest_filter='Gpu*:-GpuErrors*:GpuMultiDevice.NoSuchDevice*:GpuRender.EveryScene*:GpuRender.Golden*:GpuTrace*:GpuRender.Generated*' \
                >"$work/sanitize-$tool-tests.log" 2>&1
            row "$tool gpu tests" "exit $? : $(grep -E "(ERROR|RACECHECK) SUMMARY" "$work/sanitize-$tool-tests.log" | tail -1)"
            # The first report, if any, so that a failure can be read from the summary alone.
            grep -m3 -E "^========= (Invalid|Program hit|Error|Race|Uninit)" "$work/sanitize-$tool-tests.log" | sed 's/^/  /' >>"$summary"
            timeout 120 compute-sanitizer --tool "$tool" --error-exitcode 99 "$bin/gpurt" render scenes/whitted.txt \
                -o "$work/san.png" --device gpu --size 200x150 >"$work/sanitize-$tool-cli.log" 2>&1
            row "$tool cli render" "exit $? : $(grep -E "(ERROR|RACECHECK) SUMMARY" "$work/sanitize-$tool-cli.log" | tail -1)"
        done
    fi

    echo "=== 5. embedding example"
    for s in scenes/whitted.txt scenes/many.txt; do
        name=$(basename "$s" .txt)
        "$bin/depth_image" "$s" "$work/$name-depth.png" --check >"$work/example-$name.log" 2>&1
        row "example depth_image $name" "exit $? : $(tail -1 "$work/example-$name.log")"
    done
    "$bin/depth_image" scenes/whitted.txt "$out/whitted-normals.png" --normals >>"$work/example-whitted.log" 2>&1
    cp "$work/whitted-depth.png" "$out/" 2>/dev/null || true

    if [ $ncu = 1 ]; then
        echo "=== 6. Nsight Compute"
        "$bin/gpurt" bench --tables lights --write-scene "$work/scenes" >/dev/null
        local sc="$work/scenes/tablelights-o111-l5-d4.txt"
        for accel in none bvh; do
            timeout 200 ncu --clock-control none --kernel-name regex:render_kernel --launch-count 1 \
                --section SpeedOfLight --section Occupancy --section LaunchStats --section WarpStateStats \
                --section ComputeWorkloadAnalysis --section MemoryWorkloadAnalysis --section SchedulerStats \
                --metrics smsp__thread_inst_executed_per_inst_executed.ratio,smsp__sass_inst_executed_op_local_ld.sum,smsp__sass_inst_executed_op_local_st.sum,sm__inst_executed_pipe_fma.avg.pct_of_peak_sustained_active,sm__cycles_active.avg,sm__cycles_elapsed.avg \
                "$bin/gpurt" render "$sc" -o "$work/ncu.png" --device gpu --accel $accel >"$work/ncu-$accel.txt" 2>&1
            row "ncu (111 obj, 5 lights, d4, $accel)" "exit $?"
            grep -E "render_kernel|Duration|Compute \(SM\) Throughput|Memory Throughput|Achieved Occupancy|Theoretical Occupancy|Registers Per|thread_inst_executed_per_inst|op_local_|pipe_fma|Issue Slots Busy|No Eligible|cycles_active|cycles_elapsed|Eligible Warps|Warp Cycles Per Issued" \
                "$work/ncu-$accel.txt" | tr -s ' ' | cut -c1-110 | head -20 | sed 's/^/  /' >>"$summary"
        done
    fi

    if [ $bench = 1 ]; then
        echo "=== 7. gpurt bench"
        local args="${BENCH_ARGS:---stack-compare}"
        [ $quick = 1 ] && args="${BENCH_ARGS:---quick --size 700 --cpu-tables 6.3}"
        # shellcheck disable=SC2086
        timeout 420 "$bin/gpurt" bench $args --csv "$out/bench.csv" --svg "$out/bench-fig6.1.svg" >"$work/bench.txt" 2>"$work/bench.err"
        row "gpurt bench $args" "exit $?"
        cat "$work/bench.txt"
        sed -n '/^Targets/,/^wrote/p' "$work/bench.txt" | sed 's/^/  /' >>"$summary"
    fi
}

case "${1:-}" in
    build) build ;;
    run) shift; run_suite "$@" ;;
    *) echo "usage: tools/gpu-suite.sh build | run [--no-sanitize] [--sanitize-all] [--no-bench] [--ncu] [--quick]" >&2; exit 2 ;;
esac
