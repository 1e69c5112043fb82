#!/bin/sh
# layout_test.sh SRC — the source layout rules of core/: no file over 700
# lines, no include cycle between folders (the folder graph sorts
# topologically: tsort reports any cycle), and no function over 120 lines
# in core/ and tools/bench.c but the ones listed below, which are still to
# be split (a ratchet: a listed one that shrinks below the limit fails the
# check until it leaves the list, so the list only gets shorter).  A
# function: a line at column 0 with '(' then '{' at column 0 ... '}' at
# column 0 (the project's formatting).  TAP output.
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
# still over 120 lines (the list may only shrink)
known="rdsph_band_wall exchange_apply rdsph_cli_converge band_build compare"
funcs=$(for f in $(find . -name '*.c') ../tools/bench.c; do
    awk -v file="$f" '
        /^[a-zA-Z].*\(/ && !/;[[:space:]]*$/ { sig = $0 }
        /^\{/ { start = FNR; name = sig }
        /^\}/ { if (start) { n = FNR - start + 1; sub(/\(.*/, "", name); k = split(name, w, /[ *]+/);
                 print w[k], n, file; start = 0 } }' "$f"
done)
bad=$(printf '%s\n' "$funcs" | awk -v known="$known" '
    BEGIN { n = split(known, k, /[ \n]+/); for (i = 1; i <= n; i++) listed[k[i]] = 1 }
    $2 > 120 && !($1 in listed) { print $1 " (" $2 " lines, " $3 ")" }
    $2 <= 120 && ($1 in listed) { seen[$1] = seen[$1] " " $2 }
    $2 > 120 && ($1 in listed) { long[$1] = 1 }
    END { for (f in listed) if (!(f in long)) print f " is listed but no longer over 120 lines: take it off" }')
[ -z "$bad" ]
ok $? "no function over 120 lines but the $(echo $known | wc -w) listed${bad:+: $bad}"
tap_done
