#!/usr/bin/env bash
# mpi.render_N: `mpirun -n N gpurt_mpi_render_test` (test_mpi_render.cpp), the library's "mpi"
# backend over gpurt::mpi. usage: mpi_test.sh MPIRUN PROGRAM N. Exit 0 pass, 1 fail, 77
# skipped (no mpirun: the test needs an MPI launcher). Killed after 90 s: a hang is a failure.
set -euo pipefail
mpirun=$1 program=$2 n=$3
if [[ -z $mpirun || $mpirun == *NOTFOUND* ]] || ! command -v "$mpirun" >/dev/null; then
    echo "SKIP: no mpirun (openmpi-bin) on this machine"
    exit 77
fi
# Open MPI in containers: no single-copy (CMA needs ptrace rights), more ranks than cores.
export OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_rmaps_base_oversubscribe=1
set +e
timeout -k 5 90 "$mpirun" --allow-run-as-root --oversubscribe -n "$n" "$program" </dev/null
rc=$?
set -e
[[ $rc != 124 && $rc != 137 ]] || { echo "FAIL: mpirun -n $n hung (killed after 90 s)"; exit 1; }
exit "$rc"
