# tap.sh — what rdsph's shell tests share (sourced): tap_plan N prints the
# plan first (TAP's 1..N: a test that stops early or runs a check twice
# fails on the count), ok CODE TEXT prints a TAP line, has TEXT FRAGMENT
# checks a fragment and shows the text when it is missing, tap_skip_rest
# REASON gives every check not yet run a SKIP line (a tool the rest needs
# is missing), tap_tmp NAME makes a scratch directory removed at exit and
# enters it, tap_done checks the count and sets the exit status.
n=0 fail=0 planned=
tap_plan() {
    planned=$1
    echo "1..$1"
}
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=$((fail+1)); fi; }
has() { case "$1" in *"$2"*) return 0 ;; *) echo "# missing '$2' in:"; printf '%s\n' "$1" | head -20 | sed 's/^/#   /'; return 1 ;; esac; }
tap_skip_rest() {
    while [ "$n" -lt "${planned:-0}" ]; do n=$((n+1)); echo "ok $n # SKIP $1"; done
}
tap_tmp() {
    tmp=$(mktemp -d "/tmp/rdsph-$1.XXXXXX") || exit 1
    trap 'rm -rf "$tmp"' EXIT
    cd "$tmp" || exit 1
}
tap_done() {
    if [ -z "$planned" ]; then
        echo "1..$n"
    elif [ "$n" -ne "$planned" ]; then
        echo "# planned $planned checks, ran $n"
        fail=$((fail+1))
    fi
    [ "$fail" -eq 0 ]
}
