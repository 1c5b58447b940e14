#!/usr/bin/env bash
# make_seed_corpus.sh DUMP_UNIT_CASES OUT: writes the seed corpora of the fuzzers,
#   OUT/scene  scenes/*.txt, tests/cli/data/*, every scene text of tests/unit/test_scene_file.cpp
#              (written out by the fuzz_dump_unit_cases helper) and version-1.1 <Mesh> scenes
#              naming the meshes of fuzz/meshes (mesh paths with a '/' are made bare file
#              names: fuzz_scene refuses inputs with a '/') and version-1.2 scenes using every
#              new key and block (fuzz/meshes/uv.obj and tex.png for smooth and texture);
#   OUT/obj    fuzz/meshes/*.obj (with its MTL after a "#MTL" line), hand-made small OBJ files
#              with the features tinyobjloader parses, and the first 8 KiB of the shared meshes;
#   OUT/gltf   the glTF files of tests/unit/data/gltf (every feature and error of io/gltf.hpp,
#              buffers as data URIs) and scenes/meshes/crate.glb (a .glb with an image).
# The fuzzers then minimize these into fuzz/corpus/ (docs/robustness.md, "Fuzzing").
set -euo pipefail
dump=${1:?usage: make_seed_corpus.sh DUMP_UNIT_CASES OUT}
out=${2:?usage: make_seed_corpus.sh DUMP_UNIT_CASES OUT}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mkdir -p "$out/scene" "$out/obj" "$out/gltf"

# ---- scenes ----
for f in "$src"/scenes/*.txt "$src"/tests/cli/data/*; do
    sed -E 's#^(file:[[:space:]]*).*/#\1#' "$f" >"$out/scene/$(basename "$(dirname "$f")")_$(basename "$f")"
done
"$dump" "$out/scene"

header='scene file version 1.1
Number of lights: 1
Number of objects: 3
Number of materials: 2
<Camera>
position: 0, 0, 10
direction: 0, 0, -1
up direction: 0, 1, 0
right direction: 1, 0, 0
zoom: 40
<end>
<Screen>
width: 32
height: 24
depth: 4
<end>
<Light>
position: 5, 5, 5
color: 1, 1, 1
<end>
<Material>
shininess: 10
specular: 0.5
reflection: 0.2
refraction: 1.5
transparency: 0.3
<end>
<Material>
shininess: 0
specular: 0
reflection: 0
refraction: 1
transparency: 0
<end>
<Sphere>
position: 0, 0, -3
radius: 1
color: 1, 1, 1
material: 2
<end>'
printf '%s\n<Mesh>\nfile: tri.obj\nmaterial: 1\n<next>\nfile: cube.obj\nmaterial: 2\ncolor: 0.5, 0.5, 0.5\nposition: 1, 2, 3\nscale: 2\nrotation: 0, 45, 90\n<end>\n' "$header" >"$out/scene/mesh_two.txt"
printf '%s\n<Mesh>\nfile: cube.obj\nmaterial: 1\nscale: 1, 2, 0.5\n<end>\n<Triangle>\nvertices: 0, 0, 0; 1, 0, 0; 0, 1, 0\ncolor: 1, 0, 0\nmaterial: 1\n<end>\n' "$header" >"$out/scene/mesh_and_triangle.txt"
printf '%s\n<Mesh>\nfile: missing.obj\nmaterial: 1\n<end>\n' "$header" >"$out/scene/mesh_missing.txt"
printf '%s\n<Mesh>\nfile: colors.mtl\nmaterial: 3\n<end>\n' "$header" >"$out/scene/mesh_bad.txt"

# version 1.2 (SPEC §8): comments, no counts, the look-at camera, every new key and block
v12='scene file version 1.2
# no counts: they are optional
<Camera>
position: 0, 1, 10   # look-at form
look at: 0, 0, 0
up: 0, 1, 0
fov: 40
<end>
<Screen>
width: 32
height: 24
depth: 4
samples: 4
jitter: on
seed: 4294967295
background: 0.1, 0.2, 0.3
shadows: filtered
<end>
<Light>
position: 5, 5, 5
color: 1, 1, 1
<end>
<AreaLight>
corner: -1, 4, -1
edge1: 2, 0, 0
edge2: 0, 0, 2
color: 1, 1, 1
samples: 3, 2
jitter: on
<end>
<Material>
shininess: 10
specular: 0.5
reflection: 0
refraction: 1.5
transparency: 0.9
fresnel: on
absorption: 0.1, 0.2, 0
<end>
<Material>
shininess: 0
specular: 0
reflection: 0
refraction: 1
transparency: 0
checker: 0.1, 0.1, 0.1
checker size: 0.5
<end>
<Sphere>
position: 0, 0, -3
radius: 1
color: 1, 1, 1
material: 1
<end>
<Triangle>
vertices: -5, -1, -5; 5, -1, -5; 0, -1, 5
color: 0.9, 0.9, 0.9
material: 2
normals: 0, 1, 0; 0.1, 1, 0; 0, 1, 0.1
<end>'
printf '%s\n<Mesh>\nfile: uv.obj\nmaterial: 2\nsmooth: on\ntexture: tex.png\n<next>\nfile: tri.obj\nmaterial: 1\n<end>\n' "$v12" >"$out/scene/v12_all.txt"
printf '%s\n<Mesh>\nfile: uv.obj\nmaterial: 1\ntexture: missing.png\n<end>\n' "$v12" >"$out/scene/v12_texture_missing.txt"
printf '%s\n<Mesh>\nfile: cube.obj\nmaterial: 1\nsmooth: on\ntexture: cube.obj\n<end>\n' "$v12" >"$out/scene/v12_texture_not_image.txt"
printf 'scene file version 1.2\nNumber of lights: 0\nNumber of materials: 0\n<Camera>\nposition: 0, 0, 0\nlook at: 0, 0, 0\nup: 0, 1, 0\nfov: 90\n<end>\n<Screen>\nwidth: 4\nheight: 4\ndepth: 0\n<end>\n' >"$out/scene/v12_same_point.txt"
printf 'scene file version 1.1\nNumber of lights: 0\nNumber of objects: 0\nNumber of materials: 0\n<AreaLight>\n<end>\n' >"$out/scene/v11_arealight.txt"

# ---- OBJ ----
for f in "$src"/fuzz/meshes/*.obj; do cp "$f" "$out/obj/meshes_$(basename "$f")"; done
{ cat "$src/fuzz/meshes/cube.obj"; printf '#MTL\n'; sed 's/colors/m/' "$src/fuzz/meshes/colors.mtl"; } |
    sed 's/^mtllib colors.mtl/mtllib m.mtl/' >"$out/obj/cube_with_mtl.obj"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nf 1 2 3 4 5\n' >"$out/obj/pentagon.obj"
printf 'v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1\n' >"$out/obj/full_indices.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nl 1 2\np 3\ns 1\ng a b\no x\nusemtl none\nf 1 2 3 \\\n\n' >"$out/obj/negative_lines.obj"
printf 'v 0 0 0\nv 1e38 0 0\nv 0 1e38 0\nf 1 2 3\nv 0 0 0\nv 0 0 0\nv 0 0 0\nf 4 5 6\nf 1 2 99\n' >"$out/obj/overflow_degenerate.obj"
printf 'mtllib m.mtl\nusemtl a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n#MTL\nnewmtl a\nKa 0.1 0.1 0.1\nKd 0.2 0.3 0.4\nKs 1 1 1\nKe 0 0 0\nNs 20\nNi 1.5\nd 1\nTr 0\nillum 2\nmap_Kd -s 1 1 1 -o 0 0 0 -clamp on tex.png\nbump -bm 2 b.png\nPr 0.5\nPm 0.1\n' >"$out/obj/mtl_full.obj"
for m in suzanne teapot cow spot; do
    f="$src/../shared/meshes/$m.obj"
    [[ -f $f ]] && head -c 8192 "$f" >"$out/obj/shared_${m}_head.obj"
done
# ---- glTF ----
cp "$src"/tests/unit/data/gltf/*.gltf "$src/scenes/meshes/crate.glb" "$out/gltf/"

echo "seeds: $(ls "$out/scene" | wc -l) scenes, $(ls "$out/obj" | wc -l) OBJ files, $(ls "$out/gltf" | wc -l) glTF files in $out"
