#!/bin/sh
# install_test.sh BUILD_DIR DOC — the installed rdsph as a user meets it.
# Installs rdsph (meson install --destdir) and moves the tree to
# $HOME/opt/rdsph (a private prefix, relocated), then, with only that
# prefix's bin on PATH and its pkg-config directory as PKG_CONFIG_LIBDIR (no
# system .pc files): pkg-config --cflags rdsph needs nothing else; the
# skeleton of `rdsph new-plugin` builds, checks, installs and uninstalls with
# make; its Makefile stops with what to set when pkg-config cannot find
# rdsph; and docs/writing-plugins.md is followed literally (every block
# marked "walk", in order) to the two-species model in a case.  Also: the
# installed plugins, docs, manual page, completion and Python package are
# there and paths print canonical.  TAP output.
set -u
build=$1 doc=$2
. "$(dirname "$0")/tap.sh"
tap_plan 19
tap_tmp install
root=$tmp/root
unset RDSPH_PLUGIN_PATH RDSPH_TEMPLATE PKG_CONFIG_PATH PKG_CONFIG_SYSROOT_DIR
meson install -C "$build" --destdir "$root" --no-rebuild --quiet >install.log 2>&1
ok $? "meson install --destdir"
exe=$(find "$root" -path '*/bin/rdsph' -type f | head -n 1)
[ -x "$exe" ]; ok $? "installed command at ${exe#$root}"
export HOME="$tmp/home"
mkdir -p "$HOME/opt"
mv "$(dirname "$(dirname "$exe")")" "$HOME/opt/rdsph"
P=$HOME/opt/rdsph
pcdir=$(dirname "$(find "$P" -name rdsph.pc | head -n 1)")
export PATH="$P/bin:/usr/bin:/bin" PKG_CONFIG_LIBDIR="$pcdir"
cflags=$(pkg-config --cflags rdsph 2>&1); rc=$?
inc=$(printf '%s' "$cflags" | sed 's/^-I//; s/ *$//')
[ $rc -eq 0 ] && [ "$inc" -ef "$P/include" ] && [ -f "$inc/rdsph/model.h" ] && ! printf '%s' "$cflags" | grep -q hdf5
ok $? "pkg-config --cflags rdsph with the prefix alone: $cflags"
[ "$(pkg-config --variable=rdsph rdsph)" -ef "$P/bin/rdsph" ]
ok $? "rdsph.pc names the command: $(pkg-config --variable=rdsph rdsph)"
for f in share/man/man1/rdsph.1 share/bash-completion/completions/rdsph share/doc/rdsph/writing-plugins.md \
         share/doc/rdsph/output-format.md share/doc/rdsph/plugins-json.md share/doc/rdsph/examples/cases/annulus-robin.yaml \
         share/rdsph/python/rdsph/__init__.py share/rdsph/python/rdsph/plot.py share/rdsph/template.c; do
    [ -s "$P/$f" ] || { echo "# missing $f"; false; } || break
done
ok $? "installed: manual page, completion, docs, examples, Python package, template"
list=$(rdsph plugins 2>&1)
has "$list" "langmuir" && has "$list" "11 models" && ! printf '%s' "$list" | grep -q '\.\./'
ok $? "installed rdsph finds the installed plugins, paths canonical"
printf '%s\n' "$list" | head -n 2 | sed 's/^/# /'
rdsph help --man | grep -q '^\.TH RDSPH 1'; ok $? "rdsph help --man is a manual page"

# the skeleton, built and installed with make alone
mkdir work && cd work || exit 1
rdsph new-plugin uptake >/dev/null
ok $? "new-plugin writes a skeleton"
make -s -C uptake >make.log 2>&1 && make -s -C uptake check >check.log 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' make.log check.log
ok $rc "make && make check with the prefix alone"
make -s -C uptake install >/dev/null 2>&1 && [ -f "$(pkg-config --variable=plugindir rdsph)/uptake.so" ]
ok $? "make install puts uptake.so where rdsph searches"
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
  - {name: wall, phases: [gas, solid], model: uptake, slots: {species: A}}
time: {end: 0.2}
output: {file: out.h5}
YAML
rdsph run case.yaml --quiet >run.log 2>&1; rc=$?
[ $rc -eq 0 ] || sed 's/^/# /' run.log
s=$(rdsph series out.h5 --outputs | tail -n 1)
[ $rc -eq 0 ] && echo "$s" | awk -F, '{ exit !($3 > 0 && $2 + $3 > 0) }'
ok $? "a case names the installed model, no core rebuild: $s"
make -s -C uptake uninstall >/dev/null 2>&1
out=$(rdsph run case.yaml --dry-run 2>&1); rc=$?
[ $rc -eq 2 ] && has "$out" "no reaction model 'uptake'"
ok $? "make uninstall removes it (exit $rc)"
out=$(PKG_CONFIG_LIBDIR=/nonexistent make -C uptake 2>&1); rc=$?
[ $rc -ne 0 ] && has "$out" "pkg-config cannot find rdsph.pc: set PKG_CONFIG_PATH"
ok $? "without rdsph.pc the Makefile stops and says what to set"

# docs/writing-plugins.md, literally: every block after a "walk" marker, in
# order; a "walk: FILE" block is written to FILE, the others are run
cd "$tmp" && mkdir -p user || exit 1
awk '
    /^<!-- walk: / { file = $3; want = 1; next }
    /^<!-- walk -->/ { file = ""; want = 1; next }
    want && /^```/ { want = 0; inblk = 1;
        if (file) { nf++; print "mkdir -p \"$(dirname " file ")\" && cat > " file " <<'"'"'RDSPH_WALK_EOF'"'"'" }
        else { ns++; print "# step " ns }
        next }
    inblk && /^```/ { inblk = 0; if (file) print "RDSPH_WALK_EOF"; next }
    inblk { print }
    END { print "# " ns " command blocks, " nf " files" > "/dev/stderr" }' "$doc" > walk.sh 2>walk.count
has "$(cat walk.count)" "command blocks, 4 files" && [ "$(grep -c '^# step' walk.sh)" -ge 7 ]
ok $? "docs/writing-plugins.md: $(cat walk.count) to follow"
cd user || exit 1
sh -e "$tmp/walk.sh" >walk.log 2>&1; rc=$?
[ $rc -eq 0 ] || tail -n 30 walk.log | sed 's/^/# /'
ok $rc "the page's commands run in order with the prefix install's settings"
has "$(cat walk.log)" "passed" && has "$(cat walk.log)" "promoted 1.0"
ok $? "the two-species model passes check-plugin and is listed from the plugin directory"
s=$(rdsph series reaction.h5 --outputs 2>/dev/null | tail -n 1)
echo "$s" | awk -F, '{ exit !($3 > 0 && $6 > 0) }' && [ -s reaction.png ]
ok $? "both species reach the surface, reaction.png drawn: $s"
has "$(cat walk.log)" "12 of 12 checks passed" && has "$(cat walk.log)" "drift:wall:a_units" &&
    has "$(cat walk.log)" "converted:wall:A"
ok $? "the Langmuir-Hinshelwood walk: 12 checks passed, conversion and the laws' drift reported"
s=$(rdsph series lh.h5 --outputs 2>/dev/null | tail -n 1)
echo "$s" | awk -F, '{ exit !($8 > 0.5) }'
ok $? "the product P accumulates in the gas: $s"
tap_done
