#!/usr/bin/env bash
# docs.commands and docs.links: the README and docs/ are checked by running what they show.
#   docs_test.sh commands GPURT SOURCE_DIR WORK   run every shell block
#   docs_test.sh links    SOURCE_DIR              check every relative link
# Exit 0 pass, 1 fail.
#
# The convention (docs/design.md, "Docs that are tested"):
# - A shell block is a fenced block marked ```sh, ```bash or ```console (in a console block
#   only the lines starting with "$ " are commands). Blocks without such a mark (```, ```text,
#   ```cpp) are synopses, sample output or code: never run.
# - Every shell block runs, as one bash script under `set -euo pipefail`, in a fresh folder
#   laid out like the repository (a copy of scenes/, links to the other top-level folders and
#   build/cli/gpurt, the binary under test, also first on PATH as `gpurt`), with the CPU
#   build: --device auto renders on the CPU where there is no GPU.
# - It fails on a non-zero exit, or when a file named by `-o FILE` is missing afterwards.
# - A block that cannot run here is marked by the line right before its fence:
#     <!-- docs-test: skip REASON -->
#   (a GPU, MPI across hosts, povray, a big mesh, installing packages...). The reason is
#   printed; a marker without a reason is an error. A reason that says ".ci/run runs this
#   very command" (the README's two commands) is checked: each line of the block must be a
#   line of .ci/run.
# - Links: every [text](target) that is not http(s):, mailto: or #anchor must name a file
#   or folder that exists inside the repository; a link out of it fails.
set -euo pipefail

mode=${1:?usage: docs_test.sh commands|links ...}

doc_files() {  # the Markdown files the tests read, relative to the repository
    local src=$1 f
    # docs/*.md expands in the repository, not in the folder the test runs from (ctest runs it
    # in the build folder, where the pattern matched nothing until 2026-12-24)
    for f in README.md "$src"/docs/*.md scenes/README.md scenes/meshes/README.md examples/README.md; do
        f=${f#"$src"/}
        [[ -f $src/$f ]] && echo "$f"
    done
    return 0
}

# Prints the shell blocks of FILE as records: "BLOCK<TAB>LINE<TAB>SKIP-REASON" then the
# block's lines, then a line "\x1e" (record separator).
extract_blocks() {
    awk '
        function flush() { printf "%s", body; printf "\036\n" }
        BEGIN { inblock = 0; prev = "" }
        {
            if (!inblock && $0 ~ /^```(sh|bash|console)[ \t]*$/) {
                inblock = 1; kind = $0; sub(/^```/, "", kind); gsub(/[ \t]/, "", kind)
                reason = "-"
                if (prev ~ /^<!-- docs-test: skip/) {
                    reason = prev; sub(/^<!-- docs-test: skip[ \t]*/, "", reason); sub(/[ \t]*-->[ \t]*$/, "", reason)
                    if (reason == "") reason = "!"
                }
                printf "BLOCK\t%d\t%s\n", NR, reason
                body = ""
                next
            }
            if (inblock && $0 ~ /^```[ \t]*$/) { inblock = 0; flush(); prev = $0; next }
            if (inblock) {
                line = $0
                if (kind == "console") { if (line !~ /^\$ /) next; sub(/^\$ /, "", line) }
                body = body line "\n"
                next
            }
            prev = $0
        }
    ' "$1"
}

# The files named by -o in a script (not "-").
outputs_of() {
    grep -oE '(^|[[:space:]])-o[[:space:]]+[^[:space:];&|]+' <<<"$1" | awk '{print $2}' | grep -vx -- '-' || true
}

run_commands() {
    local gpurt src work
    gpurt=$(realpath "$1") src=$(realpath "$2") work=$3
    rm -rf "$work"
    mkdir -p "$work"
    local failures=0 ran=0 skipped=0 doc header line reason body n=0 dir out
    while IFS= read -r doc; do
        local records
        records=$(extract_blocks "$src/$doc")
        [[ -n $records ]] || continue
        while IFS= read -r -d $'\036' rec; do
            rec=${rec#$'\n'}
            [[ -n $rec ]] || continue
            header=${rec%%$'\n'*}
            body=${rec#*$'\n'}
            [[ $header == BLOCK* ]] || continue
            IFS=$'\t' read -r _ line reason <<<"$header"
            if [[ $reason == "!" ]]; then
                echo "FAIL $doc:$line: a docs-test skip marker needs a reason"
                failures=$((failures + 1))
                continue
            fi
            if [[ $reason == *".ci/run runs this very command"* ]]; then
                # Skipped here, run by CI: then CI must run exactly these lines.
                local cmd
                while IFS= read -r cmd; do
                    [[ -z $cmd || $cmd == '#'* ]] && continue
                    if ! grep -qxF -- "$cmd" "$src/.ci/run"; then
                        echo "FAIL $doc:$line: .ci/run does not run this line of the block: $cmd"
                        failures=$((failures + 1))
                    fi
                done <<<"$body"
            fi
            if [[ $reason != "-" ]]; then
                echo "SKIP $doc:$line: $reason"
                skipped=$((skipped + 1))
                continue
            fi
            n=$((n + 1))
            dir=$work/block-$n
            mkdir -p "$dir/build/cli" "$dir/bin"
            cp -r "$src/scenes" "$dir/scenes"
            local top
            for top in docs tools tests fuzz examples bench include cli cmake; do
                [[ -e $src/$top ]] && ln -s "$src/$top" "$dir/$top"
            done
            ln -s "$gpurt" "$dir/build/cli/gpurt"
            ln -s "$gpurt" "$dir/bin/gpurt"
            printf '%s' "$body" >"$dir/block.sh"
            set +e
            (cd "$dir" && PATH="$dir/bin:$PATH" timeout -k 5 120 bash -euo pipefail block.sh) >"$dir/log.txt" 2>&1
            local rc=$?
            set -e
            ran=$((ran + 1))
            if [[ $rc != 0 ]]; then
                echo "FAIL $doc:$line: exit status $rc; the block:"
                sed 's/^/    /' "$dir/block.sh"
                echo "  its output (last lines):"
                tail -n 15 "$dir/log.txt" | sed 's/^/    /'
                failures=$((failures + 1))
                continue
            fi
            while IFS= read -r out; do
                [[ -n $out ]] || continue
                if [[ ! -e $dir/$out && ! -e $out ]]; then
                    echo "FAIL $doc:$line: the block ran but wrote no $out"
                    failures=$((failures + 1))
                fi
            done < <(outputs_of "$body")
            echo "ok   $doc:$line"
        done <<<"$records"
    done < <(doc_files "$src")
    echo "docs.commands: $ran blocks run, $skipped skipped, $failures failed"
    [[ $ran -gt 0 ]] || { echo "FAIL: no shell block was found"; return 1; }
    [[ $failures == 0 ]]
}

check_links() {
    local src failures=0 checked=0 doc target path resolved
    src=$(realpath "$1")
    while IFS= read -r doc; do
        while IFS= read -r target; do
            target=${target#*](}
            target=${target%)}
            target=${target%% *}  # [text](path "title")
            case $target in
                http://* | https://* | mailto:* | '#'* | '') continue ;;
            esac
            path=${target%%#*}
            checked=$((checked + 1))
            resolved=$(realpath -m "$src/$(dirname "$doc")/$path")
            if [[ $resolved != "$src" && $resolved != "$src"/* ]]; then
                echo "FAIL $doc: the link ($target) points outside the repository"
                failures=$((failures + 1))
            elif [[ ! -e $resolved ]]; then
                echo "FAIL $doc: the link ($target) names a missing file"
                failures=$((failures + 1))
            fi
        done < <(grep -oE '\]\([^)[:space:]]+( "[^"]*")?\)' "$src/$doc" || true)
        # A path out of the repository to the shared folder of the machines it was made on.
        if grep -nE '\.\./(\.\./)*shared/' "$src/$doc"; then
            echo "FAIL $doc: names ../shared/ (outside the repository; a clone does not have it)"
            failures=$((failures + 1))
        fi
    done < <(doc_files "$src")
    echo "docs.links: $checked relative links checked, $failures failed"
    [[ $failures == 0 ]]
}

case $mode in
    commands) run_commands "${2:?GPURT}" "${3:?SOURCE_DIR}" "${4:?WORK}" ;;
    links) check_links "${2:?SOURCE_DIR}" ;;
    *) echo "usage: docs_test.sh commands GPURT SOURCE_DIR WORK | links SOURCE_DIR" >&2; exit 1 ;;
esac
