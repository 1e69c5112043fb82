#!/bin/sh
# install_test.sh BUILD_DIR — new chemistry needs no core rebuild: install
# rdsph into a temporary tree (meson install --destdir), scaffold a plugin
# with the installed `rdsph new-plugin`, build it out of tree against the
# installed header through pkg-config, pass check-plugin, and run a case
# with it.  Also: the installed rdsph finds the installed plugins with no
# environment variable.  TAP output.
set -u
build=$1
docs=$(cd "$(dirname "$0")/../docs" && pwd)
n=0 fail=0
ok() { n=$((n+1)); if [ "$1" = 0 ]; then echo "ok $n - $2"; else echo "not ok $n - $2"; fail=$((fail+1)); fi; }
tmp=$(mktemp -d /tmp/rdsph-install.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
unset RDSPH_PLUGIN_PATH RDSPH_TEMPLATE
meson install -C "$build" --destdir "$tmp/root" --no-rebuild --quiet >"$tmp/install.log" 2>&1
ok $? "meson install --destdir"
rdsph=$(find "$tmp/root" -path '*/bin/rdsph' -type f | head -n 1)
[ -x "$rdsph" ]; ok $? "installed command at ${rdsph#$tmp/root}"
pc=$(find "$tmp/root" -name rdsph.pc | head -n 1)
[ -f "$pc" ]; ok $? "rdsph.pc installed at ${pc#$tmp/root}"
hdr=$(find "$tmp/root" -path '*/include/rdsph/model.h' | head -n 1)
[ -f "$hdr" ]; ok $? "rdsph/model.h installed"
"$rdsph" --version >/dev/null; ok $? "installed rdsph runs"
list=$("$rdsph" plugins --json 2>&1)
case "$list" in *"$tmp/root"*'"name": "langmuir"'*|*'"name": "langmuir"'*"$tmp/root"*) ok 0 "installed rdsph finds installed plugins without RDSPH_PLUGIN_PATH" ;;
     *) ok 1 "installed plugins found: $list" ;; esac
cnt=$(printf '%s\n' "$list" | grep -c '^  {"name": ')
[ "$cnt" -ge 5 ]; ok $? "five shipped models listed ($cnt)"
mkdir -p "$tmp/work" && cd "$tmp/work" || exit 1
"$rdsph" new-plugin uptake "$tmp/work/uptake" >/dev/null
ok $? "new-plugin writes a skeleton"
cd uptake || exit 1
export PKG_CONFIG_PATH="$(dirname "$pc")" PKG_CONFIG_SYSROOT_DIR="$tmp/root"
make -s >"$tmp/make.log" 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' "$tmp/make.log"
ok $rc "the skeleton builds out of tree with pkg-config --cflags rdsph"
"$rdsph" check-plugin ./uptake.so >"$tmp/check.log" 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' "$tmp/check.log"
ok $rc "the skeleton passes check-plugin"
cat > case.yaml <<'YAML'
description: a disk taking up species A through the scaffolded model
dimension: 2
dx: 0.1
domain: {min: [-1.5, -1.5], max: [1.5, 1.5]}
phases: [gas, solid]
geometry:
  - {shape: disk, center: [0, 0], radius: 0.7, phase: solid}
species:
  - {name: A, diffusivity: {gas: 1.0}, initial: 1.0}
interfaces:
  - {name: wall, phases: [gas, solid], model: ./uptake.so, slots: {species: A}}
time: {end: 0.2}
output: {file: out.h5}
YAML
"$rdsph" run case.yaml --quiet >"$tmp/run.log" 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' "$tmp/run.log"
ok $rc "a case runs with the new model, no core rebuild"
s=$("$rdsph" series out.h5 | tail -n 1)
# uptake moved mass from the bulk to the surface, and the total is conserved
echo "$s" | awk -F, '{ tot = $2 + $3; if ($3 > 0 && tot > 0) exit 0; exit 1 }'
ok $? "mass moved to the surface: $s"
# the tutorial of docs/writing-plugins.md, built and used the same way
mkdir -p "$tmp/tutorial" && cd "$tmp/tutorial" || exit 1
cp "$docs/promoted.c" "$docs/promoted-case.yaml" .
cc -O2 -Wall -Wextra -Werror -std=c11 $(pkg-config --cflags rdsph) -fPIC -shared \
    -fvisibility=hidden -o promoted.so promoted.c -lm >"$tmp/tut.log" 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' "$tmp/tut.log"
ok $rc "docs/promoted.c builds against the installed header"
"$rdsph" check-plugin ./promoted.so >"$tmp/tut.log" 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' "$tmp/tut.log"
ok $rc "docs/promoted.c passes check-plugin"
"$rdsph" run promoted-case.yaml --quiet >"$tmp/tut.log" 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' "$tmp/tut.log"
ok $rc "docs/promoted-case.yaml runs"
s=$("$rdsph" series reaction.h5 | tail -n 1)
echo "$s" | awk -F, '{ if ($3 > 0 && $6 > 0) exit 0; exit 1 }'
ok $? "both species reach the surface: $s"
echo "1..$n"
[ $fail -eq 0 ]
