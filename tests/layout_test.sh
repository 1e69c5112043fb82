#!/bin/sh
# layout_test.sh SRC — the source layout rules of core/: no file over 700
# lines, no include cycle between folders (the folder graph sorts
# topologically: tsort reports any cycle), and no function over 120 lines
# in core/ and tools/bench.c.  A function: a line at column 0 with '(' then '{' at column 0 ... '}' at
# column 0, as tools/format (clang-format, BreakBeforeBraces: Linux; the CI
# checks it) writes every definition; headers' inline functions count too.
# TAP output.
set -u
src=$1
. "$(dirname "$0")/tap.sh"
tap_plan 3
cd "$src/core" || exit 1
long=$(find . -name '*.[ch]' -exec wc -l {} + | awk '$2 != "total" && $1 > 700 {print $2 " (" $1 " lines)"}')
[ -z "$long" ]
ok $? "no file under core/ exceeds 700 lines${long:+: $long}"
edges=$(for f in $(find . -name '*.[ch]'); do
    d=$(dirname "$f" | sed 's|^\./||; s|^\.$|core|')
    sed -n 's/^#include "\(.*\)"/\1/p' "$f" | while read -r inc; do
        t=$(dirname "$(realpath -m --relative-to=. "$(dirname "$f")/$inc")")
        [ "$t" = . ] && t=core
        [ "$t" != "$d" ] && echo "$d $t"
    done
done | sort -u)
cycle=$(printf '%s\n' "$edges" | tsort 2>&1 >/dev/null)
[ -z "$cycle" ]
ok $? "no include cycle between the folders of core/${cycle:+: $cycle}"
echo "# folder graph: $(printf '%s\n' "$edges" | tr '\n' ';')"
funcs=$(for f in $(find . -name '*.[ch]') ../tools/bench.c; do
    awk -v file="$f" '
        /^[A-Za-z_].*\(/ && !/;[[:space:]]*$/ { sig = $0 }
        /^\{/ { start = FNR; name = sig }
        /^\}/ { if (start) { n = FNR - start + 1
                 gsub(/__attribute__\(\([^)]*(\([^)]*\))*\)\)/, "", name)
                 sub(/\(.*/, "", name); k = split(name, w, /[ *]+/)
                 print file ":" w[k], n; start = 0 } }' "$f"
done)
bad=$(printf '%s\n' "$funcs" | awk '$2 > 120 { print $1 " (" $2 " lines)" }' | tr '\n' ' ')
[ -z "$bad" ]
ok $? "no function over 120 lines in core/ and tools/bench.c${bad:+: $bad}"
tap_done
