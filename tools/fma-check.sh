#!/usr/bin/env bash
# Where a scene is fragile to rounding, on a machine without a GPU: the same small CPU renderer
# built twice, plainly (g++ in ISO mode contracts nothing) and with fused multiply-adds
# everywhere the compiler likes (-mfma -ffp-contract=fast, roughly what nvcc does on the GPU),
# renders each scene single-threaded; the script prints, per scene, the pixels whose 8-bit
# values differ by more than 1 and the ray counts of both builds. A scene far above the GPU's
# bar (99.9 % of pixels within 1/255) here will most likely fail it on the GPU too; that is how
# dice.txt's floor, coplanar with the dice, was found (docs/gpu.md, "Floating point").
# Not exact: it also contracts code the device keeps uncontracted on purpose (the triangle
# test's edge functions use __fmul_rn there), so quads' shared edges can differ here and not
# on the GPU. A tool for finding scenes to look at, not a test.
#   tools/fma-check.sh [SCENE.txt ...]      (default: every scene of scenes/ but the big ones)
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/r.cpp" <<'CPP'
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/io/scene_file.hpp"
#include <cstdio>
int main(int argc, char** argv) {
    if (argc < 3) return 2;
    gpurt::Scene s = gpurt::read_scene_file(argv[1]);
    gpurt::build_scene_bvh(s);
    gpurt::Film f;
    gpurt::CpuRenderOptions o;
    o.threads = 1;
    const gpurt::CpuRenderResult r = gpurt::render_cpu(gpurt::make_view(s), s.camera, s.settings, f, o);
    std::FILE* out = std::fopen(argv[2], "wb");
    if (!out) return 1;
    std::fwrite(f.rgb.data(), sizeof(float), f.rgb.size(), out);
    std::fclose(out);
    std::printf("%llu %llu %llu %llu\n", static_cast<unsigned long long>(r.counts.primary),
                static_cast<unsigned long long>(r.counts.shadow), static_cast<unsigned long long>(r.counts.reflection),
                static_cast<unsigned long long>(r.counts.refraction));
}
CPP
flags=(-std=c++17 -O2 -Iinclude -I/usr/include/stb "$work/r.cpp" -ltinyobjloader -ltinygltf -ldeflate -pthread)
g++ "${flags[@]}" -o "$work/plain" &
p1=$!
g++ -mfma -mavx2 -ffp-contract=fast "${flags[@]}" -o "$work/fused" &
p2=$!
wait $p1 && wait $p2
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
    for s in scenes/*.txt; do
        case "$(basename "$s")" in showpiece.txt | dragon.txt) continue ;; esac
        scenes+=("$s")
    done
fi
printf "%-28s %12s %26s %26s\n" scene "differ>1/255" "rays plain (p/s/refl/refr)" "rays fused"
for s in "${scenes[@]}"; do
    if ! a=$(timeout 300 "$work/plain" "$s" "$work/a.bin" 2>&1) || ! b=$(timeout 300 "$work/fused" "$s" "$work/b.bin" 2>&1); then
        printf "%-28s %s\n" "$(basename "$s")" "did not render: ${a##*$'\n'}"
        continue
    fi
    d=$(python3 - "$work/a.bin" "$work/b.bin" <<'PY'
import array, sys
a = array.array('f', open(sys.argv[1], 'rb').read())
b = array.array('f', open(sys.argv[2], 'rb').read())
def byte(v):
    return int(max(0.0, min(1.0, v)) * 255 + 0.5)
n = len(a) // 3
bad = sum(1 for i in range(n) if max(abs(byte(a[3 * i + k]) - byte(b[3 * i + k])) for k in range(3)) > 1)
print(f"{100.0 * bad / max(n, 1):.3f} %")
PY
)
    printf "%-28s %12s %26s %26s\n" "$(basename "$s")" "$d" "${a// //}" "${b// //}"
done
