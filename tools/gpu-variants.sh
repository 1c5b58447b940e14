#!/usr/bin/env bash
# Several builds of one benchmark program side by side in one device call: each case (a line of
# arguments) runs every build in turn, round after round, and the table at the end gives the
# median of a number the program prints ("primitives: X ns/ray" by default) per case and build.
# For trying variants of one change on the GPU at the cost of one machine start (docs/gpu.md).
#   here:   tools/gpu-variants.sh pack NAME=BINARY ... -- CASES_FILE   (stages .carry/variants)
#   there:  tools/gpu-variants.sh run [ROUNDS] [PATTERN]               (carry [".carry/variants"])
# CASES_FILE: one case a line, the program's arguments; a line "NAME: ARGS" runs build NAME only.
# PATTERN: an extended regular expression whose first number after it is taken (default
# "^primitives: ").
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DIR="$ROOT/.carry/variants"
if [ "${1:-}" = pack ]; then
    set -e
    shift
    rm -rf "$DIR" && mkdir -p "$DIR"
    names=()
    while [ $# -gt 0 ] && [ "$1" != -- ]; do
        [[ "$1" =~ ^[A-Za-z0-9_]+=. ]] || { echo "pack: '$1' is not NAME=BINARY (NAME: letters, digits, _)" >&2; exit 2; }
        name=${1%%=*} bin=${1#*=}
        cp "$bin" "$DIR/$name"
        names+=("$name")
        shift
    done
    [ "${1:-}" = -- ] || { echo "usage: $0 pack NAME=BINARY ... -- CASES_FILE" >&2; exit 2; }
    cp "${2:?cases file}" "$DIR/cases"
    printf '%s\n' "${names[@]}" >"$DIR/names"
    strip "${names[@]/#/$DIR/}"
    for lib in $(ldd "${names[@]/#/$DIR/}" | awk '/=> \// {print $3}' | sort -u); do
        case "$(basename "$lib")" in
            libc.so* | libm.so* | libstdc++.so* | libgcc_s.so* | libpthread.so* | libdl.so* | librt.so* | ld-linux*) ;;
            libcuda.so* | libnvidia*) ;;  # the driver's: the device machine has its own
            *) cp "$lib" "$DIR/" ;;
        esac
    done
    gzip -6 "${names[@]/#/$DIR/}"
    du -sh "$DIR"
    exit 0
fi
[ "${1:-}" = run ] || { echo "usage: $0 pack NAME=BINARY ... -- CASES_FILE | run [ROUNDS] [PATTERN]" >&2; exit 2; }
rounds=${2:-2} pattern=${3:-^primitives: }
cd "$DIR" || exit 1
for g in *.gz; do [ -f "$g" ] && gunzip -f "$g"; done
mapfile -t names <names
chmod +x "${names[@]}"
export LD_LIBRARY_PATH="$DIR"
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
: >results
c=0
while IFS= read -r line; do
    line=${line%$'\r'}
    [[ "$line" =~ ^[[:space:]]*(#|$) ]] && continue
    c=$((c + 1))
    only=
    if [[ "$line" =~ ^([A-Za-z0-9_]+):[[:space:]]+(.*)$ ]]; then only=${BASH_REMATCH[1]} line=${BASH_REMATCH[2]}; fi
    if [ -n "$only" ] && ! printf '%s\n' "${names[@]}" | grep -qx "$only"; then
        echo "== case $c: no build named $only (builds: ${names[*]})" >&2
        continue
    fi
    read -ra args <<<"$line"
    echo "== case $c: $line${only:+ (build $only only)}"
    for ((r = 1; r <= rounds; ++r)); do
        for n in "${names[@]}"; do
            [ -n "$only" ] && [ "$n" != "$only" ] && continue
            out=$(./"$n" "${args[@]}" 2>&1 </dev/null)
            rc=$?
            echo "$out" | sed "s/^/[$n r$r] /" | grep -vE '^\[[^]]*\] *$'
            [ "$rc" -ne 0 ] && echo "[$n r$r] exit status $rc"
            v=$(echo "$out" | awk -v pat="$pattern" '$0 ~ pat { sub(pat, ""); if (match($0, /-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?/)) print substr($0, RSTART, RLENGTH); exit }')
            echo "$c $n ${v:-nan}" >>results
        done
    done
done <cases
echo "==== median of '$pattern' per case (rows) and build (columns)"
python3 - "${names[@]}" <<'PY'
import sys, statistics
names = sys.argv[1:]
rows = {}
for ln in open("results"):
    c, n, v = ln.split()
    rows.setdefault(int(c), {}).setdefault(n, []).append(float(v))
print("| case | " + " | ".join(names) + " |")
print("|---|" + "---|" * len(names))
for c in sorted(rows):
    cells = []
    for n in names:
        vs = [v for v in rows[c].get(n, []) if v == v]
        cells.append("%.3f" % statistics.median(vs) if vs else "")
    print("| %d | %s |" % (c, " | ".join(cells)))
PY
