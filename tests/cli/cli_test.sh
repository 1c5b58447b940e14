#!/usr/bin/env bash
# Black-box tests of the gpurt program: `cli_test.sh CASE` runs test_CASE below.
# Environment (set by tests/cli/CMakeLists.txt):
#   GPURT     the gpurt binary            PNG_INFO  the gpurt_png_info helper
#   DATA      tests/cli/data              WORK      a fresh folder for this case
#   HAS_CUDA  1 when the binary has the CUDA backend, else 0
#   CONFIG_HPP  include/gpurt/config.hpp (the version is read from it, not from the binary)
#   SOURCE_DIR  the repository (scenes/, tools/)
# Exit 0 pass, 1 fail, 77 skipped.
set -euo pipefail
# fail, skip, expect_rc, expect_one_error_line, expect_no_file, expect_no_temp_files:
# shellcheck source-path=SCRIPTDIR source=../support/test_lib.sh
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/../support/test_lib.sh"

case_name=${1:?usage: cli_test.sh CASE}
rm -rf "$WORK"
mkdir -p "$WORK"
cd "$WORK"

# run ARGS...: runs gpurt, capturing stdout.txt, stderr.txt and $rc.
run() {
    set +e
    "$GPURT" "$@" >stdout.txt 2>stderr.txt </dev/null
    rc=$?
    set -e
}

expect_stderr_matches() {
    grep -Eq -- "$1" stderr.txt || fail "stderr does not match /$1/"
}

expect_stdout_has() {
    local s
    for s in "$@"; do
        grep -Fq -- "$s" stdout.txt || fail "stdout does not mention '$s'"
    done
}

# Drops the one line a CUDA build without a usable GPU prints for --device auto.
drop_fallback_note() {
    grep -v 'so the CPU rendered; --device cpu silences this note$' stderr.txt >stderr.tmp || true
    mv stderr.tmp stderr.txt
}

# png_size FILE: prints "W H" or fails when FILE is not a valid PNG.
png_size() {
    "$PNG_INFO" "$1" | head -n 1 || fail "$1 is not a valid PNG"
}

# A scene that takes minutes to render at 1600x1200 (a screen filled with 192 reflective,
# transparent spheres at depth 6; the renderer is brute force), so a signal is sure to
# arrive while it renders, and each 16x16 tile is short, so cancelling is quick.
write_slow_scene() {
    local n=0 body="" x y
    for ((y = 0; y < 12; y++)); do
        for ((x = 0; x < 16; x++)); do
            body+="<Sphere>
position: $((x * 4 - 30)), $((y * 4 - 22)), -60
radius: 2.2
color: 0.6, 0.5, 0.4
material: 1
<end>
"
            n=$((n + 1))
        done
    done
    cat >"$1" <<EOF
scene file version 1.0
Number of lights: 2
Number of objects: $((n + 1))
Number of materials: 1
<Camera>
position: 0, 0, 0
direction: 0, 0, -1
up direction: 0, 1, 0
right direction: 1, 0, 0
zoom: 48
<end>
<Screen>
width: 64
height: 48
depth: 6
<end>
<Light>
position: 10, 40, 10
color: 1, 1, 1
<end>
<Light>
position: -30, 10, 0
color: 0.5, 0.5, 0.5
<end>
<Material>
shininess: 30
specular: 0.5
reflection: 0.5
refraction: 1.4
transparency: 0.4
<end>
<Triangle>
vertices: -200, -30, 100; 200, -30, 100; 0, -30, -400
color: 0.3, 0.3, 0.3
material: 1
<end>
$body
EOF
}

# ---- help and version ------------------------------------------------------------------

test_help() {
    run --help
    expect_rc 0
    expect_stdout_has render --version --help "Exit status" 130 143
    run render --help
    expect_rc 0
    expect_stdout_has SCENE -o --output OUT.png --encoding --exposure --jpeg-quality --exr-float .exr .pfm --device cpu gpu auto --threads --size WxH --depth \
        --stats --quiet "default: auto" "default: 0" "default: the scene's" "Exit status" \
        primary shadow reflection refraction rays/s 130 143 FILE:LINE
    [[ ! -s stderr.txt ]] || fail "help wrote to stderr"
}

test_version() {
    local want
    want=$(sed -n 's/^#define GPURT_VERSION_STRING "\(.*\)"$/\1/p' "$CONFIG_HPP")
    [[ -n $want ]] || fail "cannot read GPURT_VERSION_STRING from $CONFIG_HPP"
    run --version
    expect_rc 0
    expect_stdout_has "gpurt $want"
    if [[ $HAS_CUDA == 1 ]]; then
        expect_stdout_has "CUDA renderer: built in"
    else
        expect_stdout_has "CUDA renderer: not built in"
    fi
}

# ---- bad command lines: one line, exit 2, nothing written -------------------------------

test_bad_arguments() {
    local scene=$DATA/small.txt
    local -a cases=(
        ""                                   # no subcommand
        "frobnicate"                         # unknown subcommand
        "render"                             # no scene
        "render $scene"                      # no -o
        "render $scene -o out.png --device tpu"
        "render $scene -o out.png --threads -3"
        "render $scene -o out.png --threads many"
        "render $scene -o out.png --depth 17"
        "render $scene -o out.png --depth -1"
        "render $scene -o out.png --depth 2.5"
        "render $scene -o out.png --size 64"
        "render $scene -o out.png --size 0x48"
        "render $scene -o out.png --size 64x0"
        "render $scene -o out.png --size 16385x16"
        "render $scene -o out.png --size 64x48x2"
        "render $scene -o out.png --size -64x48"
        "render $scene -o out.png --frobnicate"
        "render $scene $scene -o out.png"
    )
    local c
    for c in "${cases[@]}"; do
        # shellcheck disable=SC2086  # word splitting of the case is intended
        run $c
        expect_rc 2 "$c"
        expect_one_error_line
        expect_no_file out.png
    done
}

# ---- option values: every option of every command, a bad value each (issue 10 item 15) ----

# expect_bad_value NAME ARGS...: `gpurt ARGS` is exit 2 with one line that names option NAME
# and says what it allows ("expected ...", or for a flag that it takes no value); nothing is
# written.
expect_bad_value() {
    local name=$1
    shift
    run "$@"
    expect_rc 2 "$@"
    expect_one_error_line
    grep -Fq -- "gpurt: $name" stderr.txt || fail "the message of 'gpurt $*' does not start with $name"
    grep -Eq -- "expected|is a flag" stderr.txt || fail "the message of 'gpurt $*' does not say what is allowed"
    expect_no_file out.png
    expect_no_file bench.csv
}

test_bad_values() {
    local s=$DATA/small.txt
    expect_bad_value SCENE render "" -o out.png
    expect_bad_value --output render "$s" -o ""
    expect_bad_value --output render "$s" -o
    expect_bad_value --device render "$s" -o out.png --device tpu
    expect_bad_value --device render "$s" -o out.png --device ""
    expect_bad_value --devices render "$s" -o out.png --devices ""
    expect_bad_value --devices render "$s" -o out.png --devices=
    expect_bad_value --devices render "$s" -o out.png --devices 0x1
    expect_bad_value --devices render "$s" -o out.png --devices 01
    expect_bad_value --threads render "$s" -o out.png --threads 0x10
    expect_bad_value --threads render "$s" -o out.png --threads 010
    expect_bad_value --threads render "$s" -o out.png --threads +2
    expect_bad_value --threads render "$s" -o out.png --threads 4097
    expect_bad_value --threads render "$s" -o out.png --threads ""
    expect_bad_value --size render "$s" -o out.png --size ""
    expect_bad_value --size render "$s" -o out.png --size 0000064x48
    expect_bad_value --size render "$s" -o out.png --size 0x40x48
    expect_bad_value --size render "$s" -o out.png --size x48
    expect_bad_value --depth render "$s" -o out.png --depth 0x5
    expect_bad_value --depth render "$s" -o out.png --depth 05
    expect_bad_value --depth render "$s" -o out.png --depth -1
    expect_bad_value --depth render "$s" -o out.png --depth ""
    expect_bad_value --accel render "$s" -o out.png --accel kd
    expect_bad_value --stats render "$s" -o out.png --stats=maybe
    expect_bad_value --quiet render "$s" -o out.png --quiet=2x
    expect_bad_value --progress render "$s" -o out.png --progress=often
    grep -q "0x5" <(run render "$s" -o out.png --depth 0x5; cat stderr.txt) || fail "the message does not show the value found"
    if [[ ${HAS_BENCH:-0} == 1 ]]; then
        expect_bad_value --tables bench --tables ""
        expect_bad_value --tables bench --tables 6.4
        expect_bad_value --tables bench --tables 6.2,
        expect_bad_value --runs bench --runs 0
        expect_bad_value --runs bench --runs 0x7
        expect_bad_value --warmup bench --warmup -1
        expect_bad_value --cpu-runs bench --cpu-runs 0x2
        expect_bad_value --cpu-tables bench --cpu-tables lamps
        expect_bad_value --threads bench --threads 0x10
        expect_bad_value --size bench --size 0
        expect_bad_value --size bench --size 0700
        expect_bad_value --max-depth bench --max-depth -1
        expect_bad_value --max-depth bench --max-depth 5
        expect_bad_value --seed bench --seed 18446744073709551616
        expect_bad_value --seed bench --seed 0x10
        expect_bad_value --csv bench --csv ""
        expect_bad_value --svg bench --svg ""
        expect_bad_value --write-scene bench --write-scene ""
        expect_bad_value --quick bench --quick=soon
        expect_bad_value --no-gpu bench --no-gpu=x
        expect_bad_value --stack-compare bench --stack-compare=x
        expect_bad_value --occupancy-compare bench --occupancy-compare=x
        expect_bad_value --no-bvh bench --no-bvh=x
        expect_bad_value --progress bench --progress=x
        expect_bad_value --quiet bench --quiet=x
        # The largest seed is in range: a run that writes the scenes of one small table.
        run bench --tables 6.3 --max-depth 0 --seed 18446744073709551615 --write-scene seeds
        expect_rc 0
    fi
    expect_bad_value --version --version=x
}

# ---- misleading command lines get a suggestion (issue 13 item 4) --------------------------

# expect_suggestion PATTERN ARGS...: exit 2, one line, matching the extended regex PATTERN.
expect_suggestion() {
    local pattern=$1
    shift
    run "$@"
    expect_rc 2 "$@"
    expect_one_error_line
    expect_stderr_matches "$pattern"
}

test_suggestions() {
    local s=$DATA/small.txt
    expect_suggestion "unknown command 'rendr'; did you mean render\?" rendr "$s" -o out.png
    expect_suggestion "unknown option --width.*did you mean --size 320x" render "$s" -o out.png --width 320
    expect_suggestion "unknown option --height.*did you mean --size WIDTHx240" render "$s" -o out.png --height 240
    expect_suggestion "unknown option -w.*--size 320x" render "$s" -o out.png -w 320
    expect_suggestion "^gpurt: -h is --help.*--size" render "$s" -o out.png -h 240
    expect_suggestion "unknown option --samples.*did you mean --spp 4\?" render "$s" -o out.png --samples 4
    expect_suggestion "unknown option --lookat.*did you mean --look-at X,Y,Z\?" render "$s" -o out.png --lookat 0,0,0
    expect_suggestion "unknown option --camera.*did you mean --eye X,Y,Z\?" render "$s" -o out.png --camera 1,2,3
    expect_suggestion "unknown option --output-file.*did you mean -o/--output\?" render "$s" --output-file out.png
    expect_suggestion "unknown option --thread .*did you mean --threads\?" render "$s" -o out.png --thread 2
    expect_suggestion "unknown option --dept .*did you mean --depth\?" render "$s" -o out.png --dept 2
    expect_suggestion "unknown option --max-depth .*did you mean --depth\?" render "$s" -o out.png --max-depth 2
    expect_suggestion "--device: expected cpu, gpu or auto, got 'gpus'; did you mean gpu\?" render "$s" -o out.png --device gpus
    expect_suggestion "unknown option --device; --device is an option of gpurt render" --device cpu render "$s" -o out.png
    expect_suggestion "unexpected argument '.*small.txt': render takes one SCENE" render "$s" "$s" -o out.png
    expect_suggestion "--threads is given more than once" render "$s" -o out.png --threads 1 --threads 2
    expect_suggestion "^gpurt: a command is required: render, bench"
    if [[ ${HAS_BENCH:-0} == 1 ]]; then
        expect_suggestion "unknown command 'bnech'; did you mean bench\?" bnech
        expect_suggestion "unknown option --depth of gpurt bench; did you mean --max-depth\?" bench --depth 2
    fi
    expect_no_file out.png
}

# ---- help texts are true of the program (issue 13 item 2) ---------------------------------

test_help_texts() {
    run render --help
    expect_rc 0
    expect_stdout_has "format 1.0, 1.1, 1.2 or 1.3" "two lights"
    grep -q "camera, light and floor" stdout.txt && fail "render --help says the quick look has one light"
    # The reader reads exactly those four versions; a 1.2 or 1.3 file without their features is the 1.0 image.
    sed 's/^scene file version 1.0$/scene file version 1.1/' "$DATA/small.txt" >v11.txt
    run render v11.txt -o v11.png --device cpu
    expect_rc 0
    sed 's/^scene file version 1.0$/scene file version 1.2/' "$DATA/small.txt" >v12.txt
    run render v12.txt -o v12.png --device cpu
    expect_rc 0
    run render "$DATA/small.txt" -o v10.png --device cpu
    cmp -s v10.png v12.png || fail "the same file marked 1.2 renders differently from 1.0"
    sed 's/^scene file version 1.0$/scene file version 1.3/' "$DATA/small.txt" >v13.txt
    run render v13.txt -o v13.png --device cpu
    expect_rc 0
    cmp -s v10.png v13.png || fail "the same file marked 1.3 renders differently from 1.0"
    sed 's/^scene file version 1.0$/scene file version 1.4/' "$DATA/small.txt" >v14.txt
    run render v14.txt -o v14.png --device cpu
    expect_rc 2
    if [[ ${HAS_BENCH:-0} == 1 ]]; then
        run bench --help
        expect_rc 0
        grep -q '{false}\|{true}' stdout.txt && fail "bench --help shows a CLI11 default marker: $(grep -o -- '--no-bvh.*' stdout.txt)"
        grep -q -- '--device gpu' stdout.txt && fail "bench --help's footer is render's (about --device gpu)"
        expect_stdout_has --no-bvh "Exit status" "--csv"
    fi
    run devices --help
    expect_rc 0
    grep -q -- '--device gpu' stdout.txt && fail "devices --help's footer is about --device gpu"
    # --stats: "1 light", "1 sphere", plural only where the count is not 1.
    run render "$DATA/small.txt" -o st.png --size 8x8 --stats --device cpu
    expect_rc 0
    grep -Eq '^scene .*: 1 sphere, 1 triangle, 1 light; 8x8' stdout.txt || fail "stats line: $(head -n 1 stdout.txt)"
    grep -Eq '\b1 (spheres|triangles|lights)\b' stdout.txt && fail "stats say '1 ...s': $(head -n 1 stdout.txt)"
    # wall: from the program's start to the file closed, so at least its stages together.
    awk '$1 == "read" || $1 == "accel" || $1 == "render" || $1 == "write" {s += $2} $1 == "wall" {t = $2; n++}
         END {exit !(n == 1 && t >= s && s > 0)}' stdout.txt || fail "stats' wall is not >= its stages: $(cat stdout.txt)"
    true
}

# ---- a good render ---------------------------------------------------------------------

test_render_png() {
    run render "$DATA/small.txt" -o small.png
    expect_rc 0
    drop_fallback_note
    [[ ! -s stdout.txt ]] || fail "a plain render printed on stdout"
    [[ ! -s stderr.txt ]] || fail "a plain render (stderr not a terminal) printed on stderr"
    [[ $(png_size small.png) == "64 48" ]] || fail "small.png is $(png_size small.png), not the scene's 64 48"
    # The centre ray hits the red sphere's lit front (n·L ≈ 0.75 with the light above and
    # behind the camera), so the centre is not black; the top-left corner sees nothing.
    local centre corner
    centre=$("$PNG_INFO" small.png 32 24 | sed -n 2p)
    corner=$("$PNG_INFO" small.png 0 0 | sed -n 2p)
    [[ $centre != "0 0 0" ]] || fail "centre pixel is black"
    read -r r g b <<<"$centre"
    ((r > g && r > b)) || fail "centre pixel $centre is not red-dominant like the sphere"
    [[ $corner == "0 0 0" ]] || fail "top-left pixel $corner is not the black background"
    expect_no_temp_files .
    # A second render over an existing file replaces it.
    run render "$DATA/small.txt" -o small.png --size 20x10
    expect_rc 0
    [[ $(png_size small.png) == "20 10" ]] || fail "the existing file was not replaced"
}

test_size() {
    run render "$DATA/small.txt" -o wide.png --size 97x31
    expect_rc 0
    [[ $(png_size wide.png) == "97 31" ]] || fail "--size 97x31 gave $(png_size wide.png)"
    run render "$DATA/small.txt" -o tall.png --size 5X300
    expect_rc 0
    [[ $(png_size tall.png) == "5 300" ]] || fail "--size 5X300 gave $(png_size tall.png)"
    # zoom scales with the width, so the field of view stays: doubling the size gives the
    # same picture at twice the resolution; the centre pixel stays on the sphere.
    run render "$DATA/small.txt" -o double.png --size 128x96
    expect_rc 0
    local c1 c2
    c1=$("$PNG_INFO" "$WORK/double.png" 64 48 | sed -n 2p)
    run render "$DATA/small.txt" -o same.png
    c2=$("$PNG_INFO" "$WORK/same.png" 32 24 | sed -n 2p)
    [[ $c1 != "0 0 0" && $c2 != "0 0 0" ]] || fail "centre pixels $c1 / $c2 should be on the sphere"
    # The sphere (radius 3 at distance 10) subtends tan = 0.3145 from the axis: 20 px either
    # side of the centre at zoom 64 (64 px wide) and 40 px at zoom 128 (128 px wide, zoom
    # scaled by 128/64). Pixel 95 of row 48 (31.5 px off centre, tan 0.246) is on the sphere
    # only if the zoom was scaled (at zoom 64 it would be tan 0.49, background); its twin at
    # 64 px wide is pixel 47 (tan 0.242). Pixels 56 / 112 (tan 0.38) are background in both.
    local bg_small bg_big on_small on_big
    bg_small=$("$PNG_INFO" same.png 56 24 | sed -n 2p)
    bg_big=$("$PNG_INFO" double.png 112 48 | sed -n 2p)
    on_small=$("$PNG_INFO" same.png 47 24 | sed -n 2p)
    on_big=$("$PNG_INFO" double.png 95 48 | sed -n 2p)
    [[ $bg_small == "0 0 0" && $bg_big == "0 0 0" ]] || fail "expected background at x=56/112: $bg_small / $bg_big"
    [[ $on_small != "0 0 0" && $on_big != "0 0 0" ]] || fail "expected the sphere at x=47/95: $on_small / $on_big (zoom not scaled?)"
}

# --spp N (SPEC §8.1) on a 1.0 scene: 1 is the scene's own image byte for byte, 4 smooths
# the sphere's silhouette, a number that is not a square is a bad argument.
test_spp() {
    run render "$DATA/small.txt" -o one.png
    expect_rc 0
    run render "$DATA/small.txt" -o spp1.png --spp 1
    expect_rc 0
    cmp -s one.png spp1.png || fail "--spp 1 changed the image"
    run render "$DATA/small.txt" -o spp4.png --spp 4
    expect_rc 0
    cmp -s one.png spp4.png && fail "--spp 4 gave the 1-sample image"
    # Pixel (37, 4) lies on the top edge of the sphere: of its four
    # samples some hit the sphere, so it is no longer the black of the 1-sample image.
    local a b
    a=$("$PNG_INFO" one.png 37 4 | sed -n 2p)
    b=$("$PNG_INFO" spp4.png 37 4 | sed -n 2p)
    read -r a1 _ _ <<<"$a"
    read -r b1 _ _ <<<"$b"
    ((a1 - b1 > 20 || b1 - a1 > 20)) || fail "the edge pixel (37, 4) hardly changed with --spp 4 ($a / $b)"
    local bad
    for bad in 3 0 2000 -4 4x; do
        run render "$DATA/small.txt" -o bad.png --spp "$bad"
        expect_rc 2
        expect_stderr_matches "--spp: expected a square number"
        expect_no_file bad.png
    done
}

# --eye / --look-at / --fov (docs/cli.md) override the scene's camera.
test_camera_options() {
    run render "$DATA/small.txt" -o base.png
    expect_rc 0
    # Same camera spelled as eye and target: the centre stays on the sphere.
    run render "$DATA/small.txt" -o same.png --eye 0,0,0 --look-at 0,0,-10
    expect_rc 0
    [[ $("$PNG_INFO" same.png 32 24 | sed -n 2p) == $("$PNG_INFO" base.png 32 24 | sed -n 2p) ]] ||
        fail "--eye 0,0,0 --look-at 0,0,-10 moved the centre pixel"
    # Looking far to the side: the sphere leaves the centre.
    run render "$DATA/small.txt" -o side.png --look-at 100,0,-10
    expect_rc 0
    [[ $("$PNG_INFO" side.png 32 24 | sed -n 2p) == "0 0 0" ]] || fail "--look-at 100,0,-10 still shows the sphere at the centre"
    # A wide field of view makes the sphere small: pixel 47 of row 24 (on it at the scene's
    # 41° vertical field of view) becomes background at 150°.
    [[ $("$PNG_INFO" base.png 47 24 | sed -n 2p) != "0 0 0" ]] || fail "pixel 47,24 should be on the sphere"
    run render "$DATA/small.txt" -o wide.png --fov 150
    expect_rc 0
    [[ $("$PNG_INFO" wide.png 47 24 | sed -n 2p) == "0 0 0" ]] || fail "--fov 150 did not widen the view"
    local args
    for args in "--fov 180" "--fov 0" "--fov abc" "--eye 1,2" "--eye 1,2,x" "--look-at 1,,2" "--eye 0,0,0 --look-at 0,0,0"; do
        # shellcheck disable=SC2086
        run render "$DATA/small.txt" -o bad.png $args
        expect_rc 2
        expect_one_error_line
        expect_no_file bad.png
    done
}

# The quick look (issue 12 item 4): an OBJ alone renders smooth, 2 x 2 samples a pixel,
# sRGB-encoded unless --encoding says otherwise; --spp overrides its samples.
test_quick_look() {
    local obj=$DATA/../../unit/data/meshes/tetra.obj
    run render "$obj" -o q.png --size 40x30 --stats --device cpu
    expect_rc 0
    expect_stdout_has "8-bit srgb"
    grep -Eq '^rays +primary +4800$' stdout.txt || fail "expected 40*30*4 primary rays: $(grep primary stdout.txt)"
    run render "$obj" -o l.png --size 40x30 --stats --device cpu --encoding linear --spp 1
    expect_rc 0
    expect_stdout_has "8-bit linear"
    grep -Eq '^rays +primary +1200$' stdout.txt || fail "--spp 1 did not override: $(grep primary stdout.txt)"
    cmp -s q.png l.png && fail "sRGB and linear quick looks are the same file"
    true
}

# The quick look of a glTF model (issue 14): .glb and .gltf alike, sRGB-encoded, 2 x 2 samples,
# the model's own textured material; the unsupported features named in one warning line.
test_gltf_quick_look() {
    local meshes=$SOURCE_DIR/scenes/meshes gltf=$SOURCE_DIR/tests/unit/data/gltf
    run render "$meshes/crate.glb" -o glb.png --size 40x30 --stats --device cpu
    expect_rc 0
    expect_stdout_has "8-bit srgb" "14 triangles" "2 lights"
    grep -Eq '^rays +primary +4800$' stdout.txt || fail "expected 40*30*4 primary rays: $(grep primary stdout.txt)"
    [[ ! -s stderr.txt ]] || fail "unexpected stderr: $(cat stderr.txt)"
    run render "$meshes/crate.gltf" -o gltf.png --size 40x30 --device cpu
    expect_rc 0
    cmp -s glb.png gltf.png || fail "the .glb and the .gltf of the crate render differently"
    # The file's camera and lights (lights_camera.gltf has three) replace the quick look's.
    run render "$gltf/lights_camera.gltf" -o lc.png --size 40x30 --device cpu
    expect_rc 0
    run render "$gltf/unsupported.gltf" -o u.png --size 40x30 --device cpu
    expect_rc 0
    [[ $(wc -l <stderr.txt) == 1 ]] || fail "expected one warning line, got: $(cat stderr.txt)"
    expect_stderr_matches "^gpurt: .*unsupported.gltf: warning: not supported, left out: Draco mesh compression, meshopt compression, skins, morph targets, sparse accessors, KTX2 images$"
    [[ -f u.png ]] || fail "u.png was not written"
    run render "$gltf/modes.gltf" -o m.png --size 40x30 --device cpu -q
    expect_rc 0
    [[ ! -s stderr.txt ]] || fail "-q did not silence the warning"
    true
}

# Malformed glTF models: one error line "gpurt: FILE: message", exit 2, no image.
test_gltf_errors() {
    local gltf=$SOURCE_DIR/tests/unit/data/gltf f
    for f in bad_index bad_missing_bin bad_accessor bad_nan bad_inf bad_cycle bad_mesh_index bad_json; do
        run render "$gltf/$f.gltf" -o bad.png --size 40x30 --device cpu
        expect_rc 2
        expect_one_error_line
        expect_stderr_matches "^gpurt: $gltf/$f.gltf: "
        expect_no_file bad.png
    done
    printf 'glTF\002\000\000\000' >trunc.glb  # a .glb cut off after its magic and version
    run render trunc.glb -o bad.png --device cpu
    expect_rc 2
    expect_one_error_line
    expect_stderr_matches "^gpurt: trunc.glb: cannot read glTF: "
    expect_no_file bad.png
    # Refused as an output: the image a .gltf reads is one of the inputs, and stays as it was.
    cp "$SOURCE_DIR/scenes/meshes/crate.gltf" "$SOURCE_DIR/scenes/meshes/crate.bin" "$SOURCE_DIR/scenes/meshes/crate.png" .
    run render crate.gltf -o crate.png --device cpu
    expect_rc 2
    expect_stderr_matches "is the input file"
    cmp -s crate.png "$SOURCE_DIR/scenes/meshes/crate.png" || fail "the texture was overwritten"
    true
}

# scenes/gltf.txt: two glTF crates by <Mesh>, a spot and a directional light.
test_gltf_scene() {
    run render "$SOURCE_DIR/scenes/gltf.txt" -o s.png --size 80x60 --stats --device cpu
    expect_rc 0
    expect_stdout_has "26 triangles"
    [[ ! -s stderr.txt ]] || fail "unexpected stderr: $(cat stderr.txt)"
    true
}

# The quick look of a model that brings its own light (docs/cli.md): the Cornell box of
# ../shared/meshes (skipped where it is absent) renders lit from its ceiling lamp (Ke 17 12 4,
# two triangle lights), without the quick look's two white lights: the lit back wall is warm
# (red well above blue), which white lights on its nearly white Kd would not make it.
test_quick_look_cornell() {
    local obj=$SOURCE_DIR/../shared/meshes/cornell/CornellBox-Original.obj
    [[ -r $obj ]] || skip "$obj is absent"
    run render "$obj" -o c.png --size 160x90 --stats --device cpu
    expect_rc 0
    # --stats counts the lamp's two triangle lights, and no quick-look light.
    grep -Eq '^scene .*, 2 lights; 160x90' stdout.txt || fail "stats line: $(head -n 1 stdout.txt)"
    [[ $(png_size c.png) == "160 90" ]] || fail "c.png is $(png_size c.png), expected 160 90"
    local shadow
    shadow=$(awk '/shadow/ {print $NF}' stdout.txt)
    ((shadow > 0)) || fail "no shadow rays: the lamp lit nothing"
    local r g b
    read -r r g b < <("$PNG_INFO" c.png 88 30 | sed -n 2p)
    ((r > 60)) || fail "the back wall at (88, 30) is dark: $r $g $b"
    ((r > b + 20)) || fail "the back wall at (88, 30) is not lit warm by the lamp: $r $g $b"
    true
}

test_depth_and_stats() {
    run render "$DATA/small.txt" -o d0.png --size 40x30 --depth 0 --stats
    expect_rc 0
    expect_stdout_has read render write primary shadow reflection refraction total rays/s " ms"
    # One primary ray per pixel; depth 0 traces no secondary rays (SPEC §5).
    local primary reflection refraction shadow total
    primary=$(awk '/primary/ {print $NF}' stdout.txt)
    reflection=$(awk '/reflection/ {print $NF}' stdout.txt)
    refraction=$(awk '/refraction/ {print $NF}' stdout.txt)
    [[ $primary == $((40 * 30)) ]] || fail "primary rays $primary, expected 1200"
    [[ $reflection == 0 && $refraction == 0 ]] || fail "depth 0 traced secondary rays ($reflection, $refraction)"
    run render "$DATA/small.txt" -o d2.png --size 40x30 --stats
    expect_rc 0
    primary=$(awk '/primary/ {print $NF}' stdout.txt)
    shadow=$(awk '/shadow/ {print $NF}' stdout.txt)
    reflection=$(awk '/reflection/ {print $NF}' stdout.txt)
    refraction=$(awk '/refraction/ {print $NF}' stdout.txt)
    total=$(awk '/total/ {print $NF}' stdout.txt)
    ((reflection > 0 && refraction > 0)) || fail "depth 2 traced no secondary rays"
    ((total == primary + shadow + reflection + refraction)) || fail "total $total is not the sum of the kinds"
    # Every primary ray that hits spawns a reflection ray (the material reflects), so
    # there are at most as many first-level reflections as primary rays, and at depth 2
    # at most 2 + 4 secondary rays per pixel in all.
    ((reflection + refraction <= 6 * primary)) || fail "more secondary rays than a depth-2 tree allows"
    cmp -s d0.png d2.png && fail "depth 0 and depth 2 gave the same image"
    true
}

test_threads_identical() {
    run render "$DATA/small.txt" -o t1.png --threads 1 --size 97x61 --device cpu
    expect_rc 0
    run render "$DATA/small.txt" -o t2.png --threads 2 --size 97x61 --device cpu
    expect_rc 0
    run render "$DATA/small.txt" -o t7.png --threads 7 --size 97x61 --device cpu
    expect_rc 0
    run render "$DATA/small.txt" -o t0.png --threads 0 --size 97x61 --device cpu
    expect_rc 0
    cmp t1.png t2.png || fail "--threads 1 and --threads 2 differ"
    cmp t1.png t7.png || fail "--threads 1 and --threads 7 differ"
    cmp t1.png t0.png || fail "--threads 1 and --threads 0 differ"
}

test_scene_warning() {
    run render "$DATA/mirrored.txt" -o m.png --device cpu
    expect_rc 0
    expect_one_error_line
    expect_stderr_matches "^gpurt: .*mirrored.txt:10: warning: "
    [[ $(png_size m.png) == "64 48" ]] || fail "the mirrored scene was not rendered"
}

# ---- bad scenes: one FILE:LINE line, exit 2, nothing written ------------------------------

# expect_bad_scene FILE LINE: LINE is the line of the offending key or tag in FILE (see
# tests/cli/data); "any" accepts any line number, "none" expects "FILE: message".
expect_bad_scene() {
    local file=$1 line=$2 pattern
    run render "$DATA/$file" -o out.png
    expect_rc 2
    expect_one_error_line
    case $line in
        any) pattern="^gpurt: .*$file:[0-9]+: " ;;
        none) pattern="^gpurt: .*$file: " ;;
        *) pattern="^gpurt: .*$file:$line: " ;;
    esac
    expect_stderr_matches "$pattern"
    expect_no_file out.png
    expect_no_temp_files .
}

test_bad_scenes() {
    expect_bad_scene bad_radius.txt 35     # radius: -3
    grep -q -- '-3' stderr.txt || fail "the radius message does not show the value found"
    expect_bad_scene bad_syntax.txt 7      # position: 0, 0 0
    expect_bad_scene bad_key.txt 17        # deep: 2
    expect_bad_scene bad_tag.txt 33        # <Ball>
    expect_bad_scene bad_material.txt 37   # material: 7 of 1
    expect_bad_scene truncated.txt any     # <Material> never closed
    expect_bad_scene bad_count.txt none    # header says 3 objects, file defines 2
}

test_missing_scene() {
    # The OS refuses the file: exit 1 (docs/cli.md, "which exit status").
    run render "$WORK/no-such-scene.txt" -o out.png
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "no-such-scene.txt"
    expect_no_file out.png
}

# A scene whose big mesh is not in the repository (scenes/dragon.txt: tools/fetch-meshes.sh
# puts it in place): exit non-zero, one line that names the one command to run, no image.
test_missing_big_mesh() {
    mkdir -p repo/scenes/meshes repo/tools
    cp "$SOURCE_DIR/scenes/dragon.txt" repo/scenes/
    cp "$SOURCE_DIR/tools/fetch-meshes.sh" repo/tools/
    # The meshes the program knows to be fetched are those the script fetches.
    grep -q 'dragon_vrip\.obj' repo/tools/fetch-meshes.sh || fail "tools/fetch-meshes.sh no longer fetches dragon_vrip.obj"
    cd repo
    run render scenes/dragon.txt -o out.png
    [[ $rc != 0 ]] || fail "a missing mesh rendered"
    expect_one_error_line
    expect_stderr_matches "dragon_vrip\.obj.*run tools/fetch-meshes\.sh to fetch it\$"
    expect_no_file out.png
    cd scenes
    run render dragon.txt -o out.png
    [[ $rc != 0 ]] || fail "a missing mesh rendered"
    expect_stderr_matches "run \.\./tools/fetch-meshes\.sh to fetch it\$"
    expect_no_file out.png
    # A mesh the script does not provide gets no such hint.
    cd ..
    sed 's/dragon_vrip\.obj/not_fetched.obj/' scenes/dragon.txt >scenes/other.txt
    run render scenes/other.txt -o out.png
    [[ $rc != 0 ]] || fail "a missing mesh rendered"
    expect_one_error_line
    ! grep -q 'fetch-meshes' stderr.txt || fail "a mesh the script does not fetch got its hint"
}

test_scene_is_folder() {
    mkdir scene-folder
    run render scene-folder -o out.png
    expect_rc 2
    expect_one_error_line
    expect_stderr_matches "scene-folder"
    expect_no_file out.png
}

test_existing_output_kept() {
    printf 'precious bytes, not a PNG\n' >out.png
    cp out.png expected.bin
    local -a cases=(
        "render $DATA/bad_radius.txt -o out.png"
        "render $DATA/truncated.txt -o out.png"
        "render $DATA/small.txt -o out.png --size 0x0"
        "render $DATA/small.txt -o out.png --depth 99"
    )
    local c
    for c in "${cases[@]}"; do
        # shellcheck disable=SC2086
        run $c
        expect_rc 2 "$c"
        cmp -s out.png expected.bin || fail "out.png changed after a failed run: $c"
    done
    run render "$WORK/missing.txt" -o out.png
    expect_rc 1
    cmp -s out.png expected.bin || fail "out.png changed after a failed run: missing scene"
    expect_no_temp_files .
}

# ---- I/O failures: one line, exit 1 ------------------------------------------------------

test_output_folder_missing() {
    run render "$DATA/small.txt" -o "$WORK/no/such/folder/out.png"
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "does not exist"
    expect_no_file "$WORK/no"
    # A file where the folder should be. (A read-only folder is not tested: CI runs as root,
    # who may write there anyway.)
    printf 'x' >plain-file
    run render "$DATA/small.txt" -o plain-file/out.png
    expect_rc 1
    expect_one_error_line
    # The output is an existing folder.
    mkdir out-folder
    run render "$DATA/small.txt" -o out-folder
    expect_rc 1
    expect_one_error_line
    # The output is checked before the scene is read: with both wrong, the output is named.
    run render "$DATA/bad_radius.txt" -o "$WORK/no/out.png"
    expect_rc 1
    expect_stderr_matches "no/out.png"
}

# ---- output formats (docs/cli.md, "Output formats") --------------------------------------

# head_hex FILE N: the first N bytes of FILE in hex, no spaces.
head_hex() { od -An -tx1 -N"$2" "$1" | tr -d ' \n'; }

test_output_formats() {
    local f
    for f in a.png A.PNG a.jpg a.jpeg a.hdr a.exr a.pfm; do
        run render "$DATA/small.txt" -o "$f" --device cpu
        expect_rc 0 "render -o $f"
        [[ -s $f ]] || fail "$f was not written"
    done
    [[ $(png_size a.png) == "64 48" && $(png_size A.PNG) == "64 48" ]] || fail "the PNGs are not 64x48"
    [[ $(head_hex a.jpg 3) == ffd8ff && $(head_hex a.jpeg 3) == ffd8ff ]] || fail "a.jpg / a.jpeg are not JPEG"
    # JPEG's frame header (SOF0: ff c0, length, precision, height, width) holds the size.
    local sof
    sof=$(od -An -tx1 -v a.jpg | tr -d ' \n' | grep -o 'ffc0[0-9a-f]\{14\}' | head -n 1)
    [[ ${sof:10:8} == 00300040 ]] || fail "a.jpg's frame header says ${sof:10:8}, not height 48 width 64"
    [[ $(head -c 10 a.hdr) == "#?RADIANCE" ]] || fail "a.hdr is not Radiance"
    grep -aq -- '-Y 48 +X 64' a.hdr || fail "a.hdr does not say -Y 48 +X 64"
    [[ $(head_hex a.exr 4) == 762f3101 ]] || fail "a.exr does not start with the OpenEXR magic number"
    [[ $(head -c 14 a.pfm | od -An -c | tr -s ' ') == " P F \n 6 4 4 8 \n - 1 . 0 \n" ]] || fail "a.pfm's header"
    [[ $(stat -c %s a.pfm) == $((14 + 64 * 48 * 12)) ]] || fail "a.pfm is $(stat -c %s a.pfm) bytes"
    # The PNG of a scene stays linear and identical whatever the writer: --encoding linear is
    # the default, --exposure 0 changes nothing, sRGB and exposure do.
    run render "$DATA/small.txt" -o lin.png --device cpu --encoding linear --exposure 0
    expect_rc 0
    cmp -s a.png lin.png || fail "--encoding linear --exposure 0 differs from the default"
    run render "$DATA/small.txt" -o srgb.png --device cpu --encoding srgb
    expect_rc 0
    cmp -s a.png srgb.png && fail "--encoding srgb gave the linear image"
    run render "$DATA/small.txt" -o bright.png --device cpu --exposure 1
    expect_rc 0
    cmp -s a.png bright.png && fail "--exposure 1 gave the same image"
    run render "$DATA/small.txt" -o q.jpg --device cpu --jpeg-quality 10
    expect_rc 0
    (($(stat -c %s q.jpg) < $(stat -c %s a.jpg))) || fail "--jpeg-quality 10 is not smaller than 90"
    run render "$DATA/small.txt" -o f.exr --device cpu --exr-float
    expect_rc 0
    (($(stat -c %s f.exr) > $(stat -c %s a.exr))) || fail "--exr-float is not larger than half"
    run render "$DATA/small.txt" -o s.jpg --device cpu --stats --encoding srgb --jpeg-quality 80 --exposure -1.5
    expect_rc 0
    expect_stdout_has "output      s.jpg: JPEG, 8-bit srgb, quality 80, exposure -1.5 EV"
    run render "$DATA/small.txt" -o s.exr --device cpu --stats
    expect_stdout_has "output      s.exr: OpenEXR, half float linear, exposure +0 EV"
    expect_no_temp_files .
}

test_output_format_errors() {
    printf 'old\n' >keep.png
    local -a cases=(
        "-o a.tiff" "-o noextension" "-o a.png.bak" "-o a."
        "-o a.exr --encoding srgb" "-o a.pfm --encoding linear" "-o a.png --jpeg-quality 50"
        "-o a.jpg --jpeg-quality 0" "-o a.jpg --jpeg-quality 101" "-o a.png --exr-float"
        "-o a.png --exposure nan" "-o a.png --exposure 65" "-o a.png --exposure inf" "-o a.png --encoding gamma"
        "-o keep.png --encoding srgb --exr-float"
    )
    local c
    for c in "${cases[@]}"; do
        # shellcheck disable=SC2086
        run render "$DATA/small.txt" $c --device cpu
        expect_rc 2 "$c"
        expect_one_error_line
    done
    run render "$DATA/small.txt" -o a.tiff
    grep -Fq "supported: .png, .jpg, .jpeg, .hdr, .exr, .pfm" stderr.txt || fail "the error does not list the formats"
    [[ $(cat keep.png) == old ]] || fail "keep.png changed"
    [[ $(find . -name 'a*' | wc -l) == 0 ]] || fail "a file was written: $(find . -name 'a*')"
    expect_no_temp_files .
}

test_output_stdout() {
    run render "$DATA/small.txt" -o file.png --device cpu
    expect_rc 0
    set +e
    "$GPURT" render "$DATA/small.txt" -o - --device cpu >piped.png 2>stderr.txt </dev/null
    rc=$?
    set -e
    expect_rc 0
    cmp -s file.png piped.png || fail "-o - did not write the PNG of -o file.png"
    expect_no_file ./-
    # --stats with -o -: the statistics go to stderr, the image alone to stdout.
    set +e
    "$GPURT" render "$DATA/small.txt" -o - --device cpu --stats >piped2.png 2>stats.txt </dev/null
    rc=$?
    set -e
    expect_rc 0
    cmp -s file.png piped2.png || fail "-o - --stats mixed text into the image"
    grep -q "output      -: PNG, 8-bit linear" stats.txt || fail "--stats with -o - did not go to stderr"
    expect_no_temp_files .
}

test_output_stdout_closed() {
    # Standard output closed: refused before rendering, exit 1.
    set +e
    "$GPURT" render "$DATA/small.txt" -o - --device cpu 2>stderr.txt >&- </dev/null
    rc=$?
    set -e
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "standard output: Bad file descriptor"
    # A pipe whose reader has gone (made so before gpurt starts, so that the write is sure to
    # fail): EPIPE, one line, exit 1 — not death by SIGPIPE (141).
    mkfifo pipe
    exec 4<>pipe 5>pipe
    exec 4<&-
    set +e
    "$GPURT" render "$DATA/small.txt" -o - --device cpu 2>stderr.txt >&5 </dev/null
    rc=$?
    set -e
    exec 5>&-
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "cannot write to standard output: Broken pipe"
    expect_no_temp_files .
}

test_output_stdout_terminal() {
    # PNG bytes on a terminal help no one: refused before rendering, exit 2.
    command -v script >/dev/null || skip "no 'script' (util-linux) to make a terminal"
    set +e
    script -qefc "'$GPURT' render '$DATA/small.txt' -o - --device cpu" /dev/null >tty.txt 2>&1 </dev/null
    rc=$?
    set -e
    expect_rc 2
    grep -q 'gpurt: -o -: standard output is a terminal' tty.txt || {
        cat tty.txt >&2
        fail "no message about the terminal"
    }
    grep -aq 'PNG' tty.txt && fail "PNG bytes reached the terminal"
    true
}

test_output_long_names() {
    # The temporary name does not grow with the output's: 250 and 255 bytes (NAME_MAX) work.
    local n250 n255 n256
    n250="$(printf 'a%.0s' {1..246}).png"
    n255="$(printf 'b%.0s' {1..251}).png"
    n256="$(printf 'c%.0s' {1..252}).png"
    [[ ${#n250} == 250 && ${#n255} == 255 ]] || fail "bad test names"
    run render "$DATA/small.txt" -o "$n250" --device cpu
    expect_rc 0 "-o <250 bytes>"
    [[ $(png_size "$n250") == "64 48" ]] || fail "the 250-byte name holds no image"
    run render "$DATA/small.txt" -o "$n255" --device cpu
    expect_rc 0 "-o <255 bytes>"
    [[ $(png_size "$n255") == "64 48" ]] || fail "the 255-byte name holds no image"
    # 256 bytes is beyond NAME_MAX: refused before rendering.
    run render "$DATA/small.txt" -o "$n256" --device cpu --stats
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "File name too long"
    [[ ! -s stdout.txt ]] || fail "it rendered before refusing the name"
    expect_no_temp_files .
}

# write_interrupted SIGNAL STATUS: a signal while the image is written (held between fsync
# and rename by the test build's pause) abandons the write: the old file stays as it was.
write_interrupted() {
    local sig=$1 want=$2 pid i tmp=""
    printf 'old image\n' >kept.png
    GPURT_TEST_PAUSE_BEFORE_RENAME_MS=4000 "$GPURT" render "$DATA/small.txt" -o kept.png --device cpu \
        >stdout.txt 2>stderr.txt </dev/null &
    pid=$!
    for ((i = 0; i < 400; i++)); do
        tmp=$(find . -maxdepth 1 -name '.gpurt-*' -size +0 | head -n 1)
        [[ -n $tmp ]] && break
        sleep 0.025
    done
    [[ -n $tmp ]] || {
        kill -s KILL "$pid" 2>/dev/null || true
        fail "no temporary file appeared (no pause before the rename in this build?)"
    }
    kill -s "$sig" "$pid"
    set +e
    wait "$pid"
    rc=$?
    set -e
    expect_rc "$want"
    expect_one_error_line
    expect_stderr_matches "interrupted by $sig; no image written"
    [[ $(cat kept.png) == "old image" ]] || fail "an interrupted write replaced the old output"
    expect_no_temp_files .
}
test_write_interrupted_sigint() { write_interrupted SIGINT 130; }
test_write_interrupted_sigterm() { write_interrupted SIGTERM 143; }

# ---- devices -----------------------------------------------------------------------------

# CUDA_VISIBLE_DEVICES="" hides every GPU, so these hold with or without CUDA and a card.
test_device_gpu_without_gpu() {
    CUDA_VISIBLE_DEVICES="" run render "$DATA/small.txt" -o gpu.png --device gpu
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "GPU"
    expect_no_file gpu.png
}

# --build (issue 16): where the BVH is built. Here the CPU renders, so every choice but gpu
# builds on the CPU and says so in --stats; --build gpu without the GPU rendering is a usage
# error, and nothing is written.
test_build_option() {
    expect_bad_value --build render "$DATA/small.txt" -o out.png --build tpu
    run render "$DATA/small.txt" -o gpu.png --device cpu --build gpu
    expect_rc 2
    expect_one_error_line
    expect_stderr_matches "--build gpu"
    expect_no_file gpu.png
    local b
    for b in cpu auto; do
        run render "$DATA/small.txt" -o "$b.png" --device cpu --build $b --stats
        expect_rc 0
        grep -Eq '^accel +[0-9.]+ ms \(bvh, [0-9]+ nodes\)' stdout.txt || fail "--build $b: no host BVH in --stats: $(grep accel stdout.txt)"
    done
    cmp -s cpu.png auto.png || fail "--build cpu and auto made different images on the CPU"
    run render "$DATA/small.txt" -o none.png --device cpu --accel none --build cpu --stats
    expect_rc 0
    grep -Eq '^accel +[0-9.]+ ms \(none\)' stdout.txt || fail "--accel none: $(grep accel stdout.txt)"
}

test_device_auto_fallback() {
    CUDA_VISIBLE_DEVICES="" run render "$DATA/small.txt" -o auto.png
    expect_rc 0
    [[ $(png_size auto.png) == "64 48" ]] || fail "auto did not render"
    if [[ $HAS_CUDA == 1 ]]; then
        expect_one_error_line
        expect_stderr_matches "CPU"
    else
        [[ ! -s stderr.txt ]] || fail "a CPU-only build printed something for --device auto"
    fi
    run render "$DATA/small.txt" -o cpu.png --device cpu
    expect_rc 0
    cmp auto.png cpu.png || fail "auto (fallen back to the CPU) differs from --device cpu"
}

# ---- the fall-back note and -q (issue 13 item 3, issue 10 item 13) --------------------------

# In a CUDA build that sees no GPU (CUDA_VISIBLE_DEVICES=""), --device auto renders on the CPU
# and says so once, after the image is written, naming --device cpu; never with -q. A CPU-only
# build has nothing to say. -q also silences scene warnings: only errors go to stderr.
test_fallback_note() {
    CUDA_VISIBLE_DEVICES="" run render "$DATA/small.txt" -o a.png
    expect_rc 0
    if [[ $HAS_CUDA == 1 ]]; then
        expect_one_error_line
        expect_stderr_matches "no usable GPU .*--device cpu silences"
    else
        [[ ! -s stderr.txt ]] || fail "a CPU-only build printed a note"
    fi
    CUDA_VISIBLE_DEVICES="" run render "$DATA/small.txt" -o q.png -q
    expect_rc 0
    [[ ! -s stderr.txt ]] || fail "-q still printed on stderr"
    CUDA_VISIBLE_DEVICES="" run render "$DATA/small.txt" -o c.png --device cpu
    expect_rc 0
    [[ ! -s stderr.txt ]] || fail "--device cpu printed a note"
    CUDA_VISIBLE_DEVICES="" run render "$DATA/mirrored.txt" -o m.png --quiet
    expect_rc 0
    [[ ! -s stderr.txt ]] || fail "--quiet still printed the scene warning"
    [[ $(png_size m.png) == "64 48" ]] || fail "the mirrored scene was not rendered with -q"
}

# An error after the scene is read (here the write, under a file-size limit of 0 with SIGXFSZ
# ignored, so that it fails with EFBIG) is exit 1 with exactly one line: in a CUDA build
# without a GPU the fall-back note does not come before it.
test_error_after_read_one_line() {
    # stderr goes through a pipe to a cat outside the limit (a file would be limited too).
    set +e
    (
        trap '' XFSZ
        ulimit -f 0
        CUDA_VISIBLE_DEVICES="" exec "$GPURT" render "$DATA/small.txt" -o big.png 2>&1 >/dev/null </dev/null
    ) | cat >stderr.txt
    rc=${PIPESTATUS[0]}
    set -e
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "big.png"
    expect_no_file big.png
}

# ---- gpurt devices and --version (issue 13 item 5) ------------------------------------------

test_devices_command() {
    CUDA_VISIBLE_DEVICES="" run devices
    expect_rc 0
    [[ ! -s stderr.txt ]] || fail "devices wrote to stderr"
    if [[ $HAS_CUDA == 1 ]]; then
        grep -Eq '^no usable GPU: .+' stdout.txt || fail "devices without a GPU does not say why: $(cat stdout.txt)"
    else
        expect_stdout_has "no usable GPU: this gpurt was built without CUDA"
    fi
    CUDA_VISIBLE_DEVICES="" run --version
    expect_rc 0
    if [[ $HAS_CUDA == 1 ]]; then
        grep -Eq '^GPU: none usable now \(.+\)' stdout.txt || fail "--version does not say no GPU is usable now"
    else
        grep -Eq '^GPU: none \(this gpurt was built without CUDA' stdout.txt || fail "--version has no GPU line"
    fi
    # Where a GPU is visible, each is listed with name, memory and compute capability.
    run devices
    expect_rc 0
    if grep -q '^GPU 0:' stdout.txt; then
        grep -Eq '^GPU 0: .+, [0-9.]+ GiB, compute capability [0-9]+\.[0-9]+: (usable|not usable: .+)$' stdout.txt ||
            fail "devices line: $(head -n 1 stdout.txt)"
    else
        grep -Eq '^no usable GPU: .+' stdout.txt || fail "devices printed neither GPUs nor why: $(cat stdout.txt)"
    fi
}

# ---- progress off a terminal (issue 13 item 6) ----------------------------------------------

# --progress with stderr in a file: plain lines ("gpurt: rendering  N% (a/b tiles), T s, about
# E left"), no carriage return; without --progress nothing (the default: only on a terminal).
test_progress_plain() {
    write_slow_scene slow.txt
    local pid flag
    for flag in --progress ""; do
        # shellcheck disable=SC2086
        "$GPURT" render slow.txt -o p.png --size 1600x1200 --threads 2 --device cpu $flag >stdout.txt 2>stderr.txt </dev/null &
        pid=$!
        sleep 3
        kill -s INT "$pid"
        set +e
        wait "$pid"
        set -e
        if [[ -n $flag ]]; then
            grep -Eq '^gpurt: rendering +[0-9]+% \([0-9]+/[0-9]+ tiles\), [0-9.]+ s, (about .* left|less than 1 s left)$' stderr.txt ||
                fail "--progress printed no plain progress line with an ETA"
            grep -q $'\r' stderr.txt && fail "--progress off a terminal wrote a carriage return"
        else
            grep -q 'gpurt: rendering' stderr.txt && fail "progress was shown off a terminal without --progress"
        fi
        expect_no_file p.png
    done
    true
}

# ---- signals -----------------------------------------------------------------------------

# interrupt SIGNAL STATUS: a long render stopped by SIGNAL ends with STATUS within 60 s,
# writes nothing and leaves no temporary file; an existing output file stays as it was.
interrupt() {
    local sig=$1 want=$2 pid i
    write_slow_scene slow.txt
    printf 'old image\n' >kept.png
    cp kept.png kept.orig
    "$GPURT" render slow.txt -o fresh.png --size 1600x1200 --threads 2 --device cpu >stdout.txt 2>stderr.txt </dev/null &
    pid=$!
    sleep 1
    kill -0 "$pid" 2>/dev/null || fail "the slow render ended before the signal"
    kill -s "$sig" "$pid"
    for ((i = 0; i < 600; i++)); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
        kill -s KILL "$pid"
        fail "gpurt still running 60 s after $sig"
    fi
    set +e
    wait "$pid"
    rc=$?
    set -e
    expect_rc "$want"
    expect_one_error_line
    expect_stderr_matches "interrupted by $sig"
    expect_no_file fresh.png
    expect_no_temp_files .

    "$GPURT" render slow.txt -o kept.png --size 1600x1200 --threads 2 --device cpu >stdout.txt 2>stderr.txt </dev/null &
    pid=$!
    sleep 1
    kill -s "$sig" "$pid"
    set +e
    wait "$pid"
    rc=$?
    set -e
    expect_rc "$want"
    cmp -s kept.png kept.orig || fail "an interrupted render changed the existing output"
    expect_no_temp_files .
}

test_sigint() { interrupt SIGINT 130; }
test_sigterm() { interrupt SIGTERM 143; }

# ---- the progress line -------------------------------------------------------------------

# progress_run QUIET_FLAG: runs the slow render on a pseudo-terminal (util-linux script)
# for 2.5 s, then interrupts it; the terminal's output lands in tty.txt.
progress_run() {
    local pid i
    rm -f gpurt.pid
    script -qefc "echo \$\$ > gpurt.pid; exec '$GPURT' render slow.txt -o p.png --size 1600x1200 --threads 2 --device cpu $1" \
        /dev/null >tty.txt 2>&1 </dev/null &
    local script_pid=$!
    for ((i = 0; i < 100; i++)); do
        [[ -s gpurt.pid ]] && break
        sleep 0.05
    done
    [[ -s gpurt.pid ]] || fail "script did not start gpurt"
    pid=$(cat gpurt.pid)
    sleep 2.5
    kill -s INT "$pid" 2>/dev/null || true
    set +e
    wait "$script_pid"
    set -e
    expect_no_file p.png
}

test_progress_line() {
    command -v script >/dev/null || skip "no 'script' (util-linux) to make a terminal"
    write_slow_scene slow.txt
    progress_run ""
    grep -Eq 'gpurt: rendering +[0-9]+% \([0-9]+/[0-9]+ tiles\)' tty.txt || {
        cat tty.txt >&2
        fail "no progress line on a terminal"
    }
    grep -Eq 'tiles\), [0-9.]+ s, (about [0-9].* left|less than 1 s left)' tty.txt || fail "the progress line has no ETA"
    grep -q 'interrupted by SIGINT' tty.txt || fail "no interruption message on the terminal"
    progress_run --quiet
    grep -q 'gpurt: rendering' tty.txt && {
        cat tty.txt >&2
        fail "--quiet still showed the progress line"
    }
    true
}

# ---- gpurt bench (bench/bench_command.cpp) -------------------------------------------------

need_bench() {
    [[ ${HAS_BENCH:-0} == 1 ]] || skip "this gpurt has no bench subcommand (GPURT_BUILD_BENCH off)"
}

# A tiny bench: one table, depth 0, 32x32, the CPU only; the CSV has a header and a row per
# scene, the SVG is written, and --write-scene writes scenes that render.
test_bench_runs() {
    need_bench
    run bench --tables 6.3 --max-depth 0 --size 32 --cpu-runs 1 --no-gpu --csv b.csv --svg b.svg
    expect_rc 0
    [[ $(wc -l <b.csv) == 5 ]] || fail "b.csv has $(wc -l <b.csv) lines, expected a header and 4 rows"
    head -n 1 b.csv | grep -q '^table,objects,lights,depth' || fail "b.csv has no header"
    expect_stdout_has "Table 6.3" "wrote b.csv"
    run bench --tables 6.3 --max-depth 0 --write-scene scenes
    expect_rc 0
    [[ $(find scenes -name '*.txt' | wc -l) == 4 ]] || fail "--write-scene did not write 4 scenes"
    run render scenes/table6.3-o20s-l3-d0.txt -o s.png --size 16x16 --device cpu
    expect_rc 0
}

# bench --quick: fewer rows (depths 0, 2, 4 of the quick objects and lights) and smaller
# frames than the full tables; the full run keeps all 95 rows at 700x700. With neither GPU
# nor CPU runs nothing is rendered, so the plan alone is checked here (docs/performance.md
# has the time of a real --quick run).
test_bench_quick() {
    need_bench
    run bench --quick --no-gpu --cpu-runs 0 --csv q.csv -q
    expect_rc 0
    [[ $(($(wc -l <q.csv) - 1)) == 24 ]] || fail "--quick planned $(($(wc -l <q.csv) - 1)) rows, expected 24"
    awk -F, 'NR > 1 && ($6 != 256 || $7 != 256) {bad = 1} END {exit bad}' q.csv || fail "--quick frames are not 256x256"
    awk -F, 'NR > 1 && $4 % 2 == 1 {bad = 1} END {exit bad}' q.csv || fail "--quick has odd depths"
    run bench --no-gpu --cpu-runs 0 --csv full.csv -q
    expect_rc 0
    [[ $(($(wc -l <full.csv) - 1)) == 95 ]] || fail "the full bench planned $(($(wc -l <full.csv) - 1)) rows, expected 95"
    awk -F, 'NR > 1 && ($6 != 700 || $7 != 700) {bad = 1} END {exit bad}' full.csv || fail "the full bench frames are not 700x700"
    # An explicit --size wins over --quick's.
    run bench --quick --no-gpu --cpu-runs 0 --size 64 --csv s.csv -q
    expect_rc 0
    awk -F, 'NR == 2 && $6 != 64 {bad = 1} END {exit bad}' s.csv || fail "--size 64 did not win over --quick"
}

# bench's CSV and SVG (issue 10 item 11): a full disk is an error (exit 1, one line); a
# missing folder is reported before the run (nothing on stdout); "wrote X" names only what was
# written.
test_bench_files() {
    need_bench
    local -a small=(bench --tables 6.3 --max-depth 0 --size 16 --cpu-runs 1 --no-gpu -q)
    if [[ -w /dev/full ]]; then
        run "${small[@]}" --csv /dev/full
        expect_rc 1
        expect_one_error_line
        expect_stderr_matches "/dev/full"
    fi
    run "${small[@]}" --csv no/such/folder/b.csv
    expect_rc 1
    expect_one_error_line
    expect_stderr_matches "^gpurt: --csv: .*no/such/folder"
    [[ ! -s stdout.txt ]] || fail "the missing --csv folder was reported after the run"
    run bench --tables 6.2 --max-depth 0 --size 16 --cpu-runs 1 --no-gpu -q --svg no/such/folder/b.svg
    expect_rc 1
    expect_stderr_matches "^gpurt: --svg: .*no/such/folder"
    [[ ! -s stdout.txt ]] || fail "the missing --svg folder was reported after the run"
    # Table 6.3 alone has no plot: no SVG, and stdout does not claim one.
    run "${small[@]}" --csv t.csv --svg t.svg
    expect_rc 0
    expect_no_file t.svg
    grep -q 't.svg' stdout.txt && fail "bench says it wrote t.svg: $(grep t.svg stdout.txt)"
    expect_stdout_has "wrote t.csv"
    # Progress off a terminal: nothing by default, never a carriage return.
    run bench --tables 6.3 --max-depth 0 --size 16 --cpu-runs 1 --no-gpu --csv p.csv
    expect_rc 0
    grep -q $'\r' stderr.txt && fail "bench wrote carriage returns into a file"
    [[ ! -s stderr.txt ]] || fail "bench printed progress off a terminal without --progress"
    # With --progress: plain lines. The first comes after 1 s, so it is required only where
    # the run took longer than 2 s (on a fast machine these 16 rows may take less).
    local t0=$SECONDS
    run bench --tables lights --max-depth 1 --size 128 --cpu-runs 2 --no-gpu --progress --csv p.csv
    expect_rc 0
    grep -q $'\r' stderr.txt && fail "bench --progress wrote carriage returns into a file"
    if ((SECONDS - t0 > 2)); then
        grep -Eq '^gpurt: bench +[0-9]+% \([0-9]+/16 rows\), [0-9.]+ s' stderr.txt || fail "bench --progress printed no plain line"
    fi
    true
}

fn="test_$case_name"
declare -F "$fn" >/dev/null || {
    echo "no such test case: $case_name" >&2
    exit 1
}
"$fn"
echo "ok [$case_name]"
