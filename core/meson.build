version_h = vcs_tag(input : 'version.h.in', output : 'version.h',
  command : ['git', '-C', meson.project_source_root(), 'describe', '--always', '--dirty', '--tags'],
  fallback : 'unknown')

core_sources = files(
  'util.c',
  'version.c',
  'plugin/loader.c',
  'plugin/guard.c',
  'plugin/elf.c',
  'plugin/conformance.c',
  'plugin/conformance_v2.c',
  'cli/main.c',
  'cli/plugins.c',
  'cli/new_plugin.c',
  'cli/run.c',
  'cli/run_report.c',
  'cli/compare.c',
  'cli/compare_curves.c',
  'cli/post.c',
  'cli/post_read.c',
  'cli/plot.c',
  'cli/opts.c',
  'cli/converge.c',
  'cli/converge_interp.c',
  'cli/upscale.c',
  'cli/upscale_uptake.c',
  'cli/reference.c',
  'case/node.c',
  'case/schema.c',
  'case/case.c',
  'case/time.c',
  'case/shapes.c',
  'case/species.c',
  'case/interfaces.c',
  'case/emit.c',
  'case/variants.c',
  'case/image.c',
  'case/expr.c',
  'chem/sym.c',
  'chem/sym_parse.c',
  'chem/sym_tape.c',
  'case/mech.c',
  'case/mech_model.c',
  'case/mech_emit.c',
  'case/mech_units.c',
  'geometry/geometry.c',
  'geometry/shape.c',
  'lattice/lattice.c',
  'scene/volumes.c',
  'effects/boundaries.c',
  'effects/bulk_diffusion.c',
  'effects/bulk_dirichlet.c',
  'effects/bulk_walls.c',
  'effects/bulk_curved.c',
  'effects/bulk_sharp.c',
  'effects/bulk_jumps.c',
  'effects/bulk_parallel.c',
  'effects/bulk_diffusion_naive.c',
  'effects/bulk_operator.c',
  'effects/bulk_solve.c',
  'effects/bulk_implicit.c',
  'effects/bulk_rkl2.c',
  'effects/interface_band.c',
  'effects/band_wall.c',
  'effects/band_areas.c',
  'effects/band_split.c',
  'effects/surface_cuts.c',
  'effects/surface_diffusion.c',
  'effects/surface_norm.c',
  'effects/surface_positive.c',
  'effects/surface_pairs.c',
  'effects/surface_diffusion_naive.c',
  'effects/surface_average.c',
  'effects/surface_average_naive.c',
  'effects/exchange.c',
  'effects/exchange_commit.c',
  'effects/exchange_newton.c',
  'effects/exchange_rate.c',
  'effects/exchange_v2.c',
  'effects/bulk_reaction.c',
  'effects/reservoirs.c',
  'scene/scene.c',
  'scene/decompose.c',
  'integrate/plan.c',
  'integrate/sim.c',
  'integrate/advance.c',
  'api/api.c',
  'api/fields.c',
  'api/check.c',
  'integrate/initial.c',
  'integrate/estimate.c',
  'integrate/ledger.c',
  'integrate/accuracy.c',
  'effects/multigrid.c',
  'integrate/steady.c',
  'integrate/distribute.c',
  'par/balance.c',
  'par/par.c',
  'io/output.c',
  'io/xdmf.c',
  'io/restart.c',
  'io/lock.c',
  'io/inputs.c',
  'io/series.c',
  'io/share.c',
  'io/describe.c',
  'io/h5util.c',
  'reference/cylinder.c',
  'reference/sphere.c',
  'reference/ode.c',
)

core_args = [
  '-DRDSPH_PLUGIN_DIR="@0@"'.format(get_option('prefix') / plugindir),
  '-DRDSPH_PLUGIN_RELDIR="@0@"'.format(plugin_reldir),
  '-DRDSPH_BUILD_ROOT="@0@"'.format(meson.project_build_root()),
  '-DRDSPH_SOURCE_ROOT="@0@"'.format(meson.project_source_root()),
  '-DRDSPH_DATADIR="@0@"'.format(get_option('prefix') / get_option('datadir') / 'rdsph'),
  '-DRDSPH_TEMPLATE="@0@"'.format(get_option('prefix') / get_option('datadir') / 'rdsph' / 'template.c'),
]

# fuzzing (tests/fuzz): the library, not the plugins it dlopens and closes,
# carries libFuzzer's coverage hooks
if get_option('fuzz')
  core_args += ['-fsanitize=fuzzer-no-link']
endif

# The core is compiled once, into a static library that the tests and
# tools link (they reach inside it), and made the shared librdsph, which
# exports only the C API of rdsph/rdsph.h (the version script; SONAME
# librdsph.so.0) for programs and the Python package.
librdsph_core = static_library('rdsph_core', core_sources, version_h,
  include_directories : incdir,
  dependencies : deps,
  c_args : core_args,
  pic : true)

api_map = files('api/rdsph.map')
librdsph = shared_library('rdsph',
  link_whole : librdsph_core,
  dependencies : deps,
  version : meson.project_version(),
  soversion : meson.project_version().split('.')[0],
  link_args : ['-Wl,--version-script=' + meson.current_source_dir() / 'api' / 'rdsph.map'],
  link_depends : api_map,
  install : true)

# what the tests and tools link: the whole core, internal names included
rdsph_dep = declare_dependency(link_with : librdsph_core,
  include_directories : [incdir, include_directories('.')],
  dependencies : deps)

rdsph_exe = executable('rdsph', 'cli/rdsph.c',
  include_directories : incdir,
  link_with : librdsph,
  install : true,
  install_rpath : '$ORIGIN/..' / get_option('libdir'))

# rdsph.pc is what a reaction plugin builds with: the include directory of
# rdsph/model.h and nothing to link (a plugin imports nothing from the
# core), plus where things are: plugindir (make install), rdsph (the
# command, for make check), pythondir (rdsph.read).  librdsph.pc is for
# programs that embed the library.  Both relocatable (pkgconfig.relocatable
# in meson.build): a tree installed anywhere works with PKG_CONFIG_PATH.
pkg = import('pkgconfig')
pc_vars = ['plugindir=${libdir}/rdsph/plugins',
           'bindir=${prefix}/' + get_option('bindir'),
           'rdsph=${bindir}/rdsph',
           'pythondir=${prefix}/' + get_option('datadir') / 'rdsph' / 'python',
           'docdir=${prefix}/' + get_option('datadir') / 'doc' / 'rdsph']
pkg.generate(name : 'rdsph',
  description : 'rdsph reaction plugins: the model API (rdsph/model.h)',
  version : meson.project_version(),
  filebase : 'rdsph',
  variables : pc_vars)
pkg.generate(librdsph, name : 'librdsph',
  description : 'SPH reaction-diffusion with pluggable interfacial chemistry (the library)',
  filebase : 'librdsph',
  variables : pc_vars)
