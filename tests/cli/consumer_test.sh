#!/usr/bin/env bash
# cli.consumer: install this build tree into a temporary prefix, build tests/consumer against
# it with find_package(gpurt), run it, and run the installed gpurt program.
# usage: consumer_test.sh CMAKE BUILD_DIR CONSUMER_SOURCE WORK GENERATOR CXX_COMPILER
set -euo pipefail
cmake=$1 build=$2 source=$3 work=$4 generator=$5 cxx=$6

rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log" || {
    cat "$work/install.log" >&2
    echo "FAIL: cmake --install" >&2
    exit 1
}
[[ -f $work/prefix/include/gpurt/trace.hpp ]] || { echo "FAIL: headers not installed" >&2; exit 1; }
ls "$work"/prefix/lib*/cmake/gpurt/gpurtConfig.cmake >/dev/null || { echo "FAIL: no gpurtConfig.cmake" >&2; exit 1; }

"$cmake" -S "$source" -B "$work/build" -G "$generator" -DCMAKE_CXX_COMPILER="$cxx" \
    -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release
"$cmake" --build "$work/build"
"$work/build/gpurt_consumer"

# The program is installed too, and runs from the prefix.
if [[ -x $work/prefix/bin/gpurt ]]; then
    "$work/prefix/bin/gpurt" --version
else
    echo "FAIL: bin/gpurt was not installed" >&2
    exit 1
fi
echo "ok [consumer]"
