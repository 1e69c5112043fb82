# tap.sh — what rdsph's shell tests share (sourced): ok CODE TEXT prints a
# TAP line, has TEXT FRAGMENT checks a fragment and shows the text when it
# is missing, tap_tmp NAME makes a scratch directory removed at exit and
# enters it, tap_done prints the plan and sets the exit status.
n=0 fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=$((fail+1)); fi; }
has() { case "$1" in *"$2"*) return 0 ;; *) echo "# missing '$2' in:"; printf '%s\n' "$1" | head -20 | sed 's/^/#   /'; return 1 ;; esac; }
tap_tmp() {
    tmp=$(mktemp -d "/tmp/rdsph-$1.XXXXXX") || exit 1
    trap 'rm -rf "$tmp"' EXIT
    cd "$tmp" || exit 1
}
tap_done() {
    echo "1..$n"
    [ "$fail" -eq 0 ]
}
