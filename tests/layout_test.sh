#!/bin/sh
# layout_test.sh SRC — the source layout rules of core/: no file over 700
# lines, and no include cycle between folders (the folder graph sorts
# topologically: tsort reports any cycle).  TAP output.
set -u
src=$1
. "$(dirname "$0")/tap.sh"
tap_plan 2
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
tap_done
