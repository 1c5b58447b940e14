#!/usr/bin/env bash
# The "mesh-rays" benchmark (shared/bench/PEERS.md) on the device machine, our GPU and CPU
# paths and Embree on the same rays, for the bunny and the dragon.
#   here:  tools/bench-mesh.sh pack BUILD_DIR   (copies binaries, libraries, meshes into .carry/)
#   there: tools/bench-mesh.sh run              (carry .carry; writes $OUT/mesh_rays.csv)
# and the load time of the dragon as OBJ and as glTF (bench/load_gltf.cpp, issue 14):
# $OUT/load_gltf.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-run}
if [ "$mode" = pack ]; then
  build=${2:?build dir}
  mkdir -p .carry/bin .carry/lib .carry/meshes
  cp "$build"/bench/gpurt_mesh_rays "$build"/bench/gpurt_embree_peer "$build"/bench/gpurt_render_scene \
     "$build"/bench/gpurt_bvh_build "$build"/bench/gpurt_load_gltf .carry/bin/
  cp /lib/x86_64-linux-gnu/libtbb.so.12 /lib/x86_64-linux-gnu/libtinyobjloader.so.2rc10 \
     /lib/x86_64-linux-gnu/libtinygltf.so.2d /lib/x86_64-linux-gnu/libstb.so.0 .carry/lib/
  [ -f .carry/lib/libembree3.so.3.gz ] || gzip -9 -c /lib/x86_64-linux-gnu/libembree3.so.3 > .carry/lib/libembree3.so.3.gz
  m=../shared/meshes
  cp $m/stanford-bunny.obj .carry/meshes/
  [ -f .carry/meshes/dragon_vrip.obj.gz ] || gzip -9 -c $m/dragon_vrip.obj > .carry/meshes/dragon_vrip.obj.gz
  du -sh .carry
  exit 0
fi
out=${OUT:-/tmp/out}
mkdir -p "$out"
[ -f .carry/lib/libembree3.so.3 ] || gunzip -k .carry/lib/libembree3.so.3.gz
[ -f .carry/meshes/dragon_vrip.obj ] || gunzip -k .carry/meshes/dragon_vrip.obj.gz
export LD_LIBRARY_PATH=$PWD/.carry/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv,noheader || true
nproc
# BVH build time against the thread count (the build target is for the host's 16 cores).
.carry/bin/gpurt_bvh_build .carry/meshes/dragon_vrip.obj 1 4 8 16
# Whole frames: the dragon (and the bunny) on a mirror floor with a glass sphere, 2 lights,
# depth 3, all rays counted; the scene files name ../../shared/meshes, here .carry/meshes.
for s in bunny dragon; do
  sed "s|file: .*/\(.*\.obj\)|file: $PWD/.carry/meshes/\1|" scenes/$s.txt > "/tmp/$s.txt"
  png=/tmp/$s-gpu.png; [ $s = dragon ] && png=$out/dragon-gpu.png
  .carry/bin/gpurt_render_scene "/tmp/$s.txt" --png "$png" ${RENDER_ARGS:-}
done
for mesh in stanford-bunny.obj dragon_vrip.obj; do
  .carry/bin/gpurt_mesh_rays .carry/meshes/$mesh --csv "$out/mesh_rays.csv" ${MESH_RAYS_ARGS:-}
  .carry/bin/gpurt_embree_peer .carry/meshes/$mesh --threads 16 --csv "$out/embree.csv" ${EMBREE_ARGS:-}
done
# glTF against OBJ: the dragon's load time both ways (the .glb written by the tool itself).
.carry/bin/gpurt_load_gltf .carry/meshes/dragon_vrip.obj 5 | tee "$out/load_gltf.txt"
.carry/bin/gpurt_load_gltf .carry/meshes/dragon_vrip.obj 5 --copies 2 | tee -a "$out/load_gltf.txt"  # 1.74M triangles
