# rdsph test suites.  Tests find plugins through the build tree
# (RDSPH_PLUGIN_PATH), never the installed tree.
test_env = environment()
test_env.set('RDSPH_PLUGIN_PATH', plugin_build_dir)
test_env.set('RDSPH_TEMPLATE', meson.project_source_root() / 'plugins' / 'template.c')
test_env.set('OMP_NUM_THREADS', '1')
test_env.set('OMP_WAIT_POLICY', 'passive')
# run-time calibrations of the tests stay in the build tree
test_env.set('RDSPH_CACHE_DIR', meson.project_build_root() / 'test-cache')
test_inc = include_directories('.', '../core')

unit_ref = executable('unit_reference', 'unit_reference.c',
  dependencies : rdsph_dep, include_directories : test_inc)
test('reference', unit_ref, suite : 'unit', protocol : 'tap', env : test_env)

src_root_arg = '-DRDSPH_SOURCE_ROOT="@0@"'.format(meson.project_source_root())
val_annulus = executable('validation_annulus', 'validation_annulus.c',
  dependencies : rdsph_dep, include_directories : test_inc, c_args : src_root_arg)
foreach w : ['noflux', 'neumann', 'robin', 'robin-steady', 'robin-stiff', 'shell']
  test('annulus-' + w, val_annulus, args : [w], suite : 'validation', protocol : 'tap',
       env : test_env, timeout : 600)
endforeach

val_bulk_time = executable('validation_bulk_time', 'validation_bulk_time.c',
  dependencies : rdsph_dep, include_directories : test_inc, c_args : src_root_arg)
test('bulk-time', val_bulk_time, suite : 'validation', protocol : 'tap', env : test_env,
     timeout : 600)
val_coupled = executable('validation_coupled', 'validation_coupled.c',
  dependencies : rdsph_dep, include_directories : test_inc, c_args : src_root_arg)
test('coupled', val_coupled, suite : 'validation', protocol : 'tap', env : test_env,
     timeout : 600)

subdir('fixtures')
subdir('fuzz')
test('fixtures-and-symbols', find_program('sh'),
  args : [files('plugins_test.sh'), rdsph_exe.full_path(), fixture_dir, plugin_build_dir],
  depends : fixtures + plugin_targets + [rdsph_exe],
  suite : 'plugin', protocol : 'tap', env : test_env)
foreach p : shipped_plugins
  test('check-plugin-' + p, rdsph_exe, args : ['check-plugin', p],
    depends : plugin_targets, suite : 'conformance', env : test_env)
endforeach
test('install-and-new-plugin', find_program('sh'),
  args : [files('install_test.sh'), meson.project_build_root(),
          meson.project_source_root() / 'docs' / 'writing-plugins.md'],
  depends : plugin_targets + [rdsph_exe, librdsph],
  suite : 'plugin', protocol : 'tap', is_parallel : false, timeout : 300)
test('malformed-cases', find_program('sh'),
  args : [files('input_test.sh'), rdsph_exe.full_path(), meson.current_source_dir() / 'input'],
  depends : plugin_targets + [rdsph_exe], suite : 'validation', protocol : 'tap',
  env : test_env, timeout : 300)

unit_core = executable('unit_core', 'unit_core.c', dependencies : rdsph_dep,
  include_directories : test_inc, c_args : src_root_arg)
test('core', unit_core, args : [fixture_dir], depends : fixtures + plugin_targets,
  suite : 'unit', protocol : 'tap', env : test_env, timeout : 600)

foreach t : ['unit_lattice', 'unit_geometry', 'unit_balance']
  exe = executable(t, t + '.c', dependencies : rdsph_dep, include_directories : test_inc,
    c_args : src_root_arg)
  test(t.substring(5), exe, suite : 'unit', protocol : 'tap', env : test_env, timeout : 300)
endforeach
val_surface = executable('validation_surface', 'validation_surface.c',
  dependencies : rdsph_dep, include_directories : test_inc, c_args : src_root_arg)
foreach w : ['competitive', 'circle', 'sphere', 'langmuir', 'order', 'harmonic', 'consistent']
  test('surface-' + w, val_surface, args : [w], suite : 'validation', protocol : 'tap',
       env : test_env, timeout : 900)
endforeach
val_chem = executable('validation_chemistry', 'validation_chemistry.c',
  dependencies : [rdsph_dep, dependency('gsl')], include_directories : test_inc,
  c_args : src_root_arg)
test('chemistry', val_chem, args : [fixture_dir], depends : fixtures + plugin_targets,
     suite : 'validation', protocol : 'tap', env : test_env, timeout : 300)
val_mech = executable('validation_mechanism', 'validation_mechanism.c',
  dependencies : [rdsph_dep, dependency('gsl')], include_directories : test_inc,
  c_args : src_root_arg)
test('mechanism', val_mech, depends : plugin_targets, suite : ['validation', 'plugin'], protocol : 'tap',
     env : test_env, timeout : 300)
test('viewers', find_program('sh'), args : [files('viewers_test.sh'), rdsph_exe.full_path()],
  depends : [rdsph_exe] + plugin_targets, suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 300)
test('mechanism-cli', find_program('sh'),
  args : [files('mechanism_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'include'],
  depends : [rdsph_exe] + plugin_targets, suite : 'plugin', protocol : 'tap', env : test_env,
  timeout : 300)
test('abi1-plugins', find_program('sh'),
     args : [files('abi1_test.sh'), rdsph_exe, abi1_dir, plugin_build_dir],
     depends : abi1_plugins + plugin_targets + [rdsph_exe], suite : 'plugin', protocol : 'tap',
     env : test_env, timeout : 300)
val_walls = executable('validation_walls', 'validation_walls.c', dependencies : rdsph_dep,
  include_directories : test_inc, c_args : src_root_arg)
test('thin-walls', val_walls, suite : 'validation', protocol : 'tap', env : test_env,
     timeout : 300)
test('walls-fem', find_program('sh'),
  args : [files('walls_fem_test.sh'), rdsph_exe.full_path(),
          meson.project_source_root() / 'tools' / 'wall-study'],
  depends : plugin_targets + [rdsph_exe], suite : 'validation', protocol : 'tap', env : test_env,
  timeout : 300)
test('run-profile-series', find_program('sh'),
  args : [files('run_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 300)
stab = executable('stability', 'stability.c', dependencies : rdsph_dep,
  include_directories : test_inc, c_args : src_root_arg)
foreach w : ['langmuir', 'competitive', 'contrast', 'fringes', 'saturation', 'explicit', 'long', 'units', 'front',
             'cutcells', 'positive', 'roundoff', 'refill']
  test('stability-' + w, stab, args : [w], suite : 'stability', protocol : 'tap', env : test_env,
       timeout : 900)
endforeach
test('porous-case3', find_program('sh'),
  args : [files('slow_porous.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'slow', protocol : 'tap', env : test_env,
  timeout : 3600)
test('layout', find_program('sh'), args : [files('layout_test.sh'), meson.project_source_root()],
  suite : 'unit', protocol : 'tap')
test('compare', find_program('sh'),
  args : [files('compare_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 300)
test('hostile-inputs', find_program('sh'),
  args : [files('hostile_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'input', protocol : 'tap', env : test_env,
  timeout : 300)
test('resolved-roundtrip', find_program('sh'),
  args : [files('roundtrip_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'validation', protocol : 'tap',
  env : test_env, timeout : 300)
test('signals', find_program('sh'),
  args : [files('signal_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 120)
test('restart', find_program('sh'),
  args : [files('restart_test.sh'), rdsph_exe.full_path()],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 600)
test('full-disk', find_program('sh'),
  args : [files('disk_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 60)
test('plot-and-reader', find_program('sh'),
  args : [files('plot_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 300)
test('command-line', find_program('sh'),
  args : [files('cli_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 120)
test('converge', find_program('sh'),
  args : [files('converge_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'validation', protocol : 'tap', env : test_env,
  timeout : 300)
test('upscale', find_program('sh'),
  args : [files('upscale_test.sh'), rdsph_exe.full_path()],
  depends : plugin_targets + [rdsph_exe], suite : 'validation', protocol : 'tap', env : test_env,
  timeout : 300)
test('estimates-print', find_program('sh'),
  args : [files('estimate_plan_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 300)
# wall-clock ratios: run by hand on an idle machine (meson test --suite slow)
test('estimates', find_program('sh'),
  args : [files('estimate_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'slow', protocol : 'tap', env : test_env,
  timeout : 300)
val_wall = executable('validation_wall', 'validation_wall.c', dependencies : rdsph_dep,
  include_directories : test_inc, c_args : src_root_arg)
test('robin-plane', val_wall, suite : 'validation', protocol : 'tap', env : test_env, timeout : 300)
val_sym = executable('validation_symmetry', 'validation_symmetry.c', dependencies : rdsph_dep,
  include_directories : test_inc, c_args : src_root_arg)
test('symmetry-faces', val_sym, suite : 'validation', protocol : 'tap', env : test_env,
  depends : plugin_targets, timeout : 300)

# distributed runs (an MPI build): bitwise the serial results on 1-4 ranks
if use_mpi.enabled()
  test('distributed', find_program('sh'),
    args : [files('mpi_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
    depends : plugin_targets + [rdsph_exe], suite : 'mpi', protocol : 'tap', env : test_env,
    is_parallel : false, timeout : 600)
endif
val_jumps = executable('validation_jumps', 'validation_jumps.c',
  dependencies : [rdsph_dep, dependency('gsl')], include_directories : test_inc,
  c_args : src_root_arg)
test('diffusivity-jumps', val_jumps, suite : 'validation', protocol : 'tap', env : test_env,
     timeout : 600)
test('plugin-faults', find_program('sh'),
  args : [files('plugin_faults_test.sh'), rdsph_exe.full_path(), fixture_dir, plugin_build_dir],
  depends : fixtures + plugin_targets + [rdsph_exe], suite : 'input', protocol : 'tap',
  env : test_env, timeout : 120)
test('writers-and-restarts', find_program('sh'),
  args : [files('writers_test.sh'), rdsph_exe.full_path(), plugin_build_dir],
  depends : plugin_targets + [rdsph_exe], suite : 'input', protocol : 'tap', env : test_env,
  timeout : 180)
# the C API as a program uses it: linked to the shared librdsph alone
unit_api = executable('unit_api', 'unit_api.c', link_with : librdsph,
  include_directories : incdir, c_args : ['-D_POSIX_C_SOURCE=200809L'])
test('c-api', unit_api, args : [meson.project_source_root() / 'cases', plugin_build_dir],
  depends : plugin_targets, suite : 'unit', protocol : 'tap', timeout : 120)
# (a program built by hand, or Python, cannot load a sanitizer build's
# library: those two skip there; unit_api.c runs the API under them)
sanitized = get_option('b_sanitize') != 'none' ? 'sanitized' : 'plain'
test('c-api-example', find_program('sh'),
  args : [files('api_example_test.sh'), meson.project_source_root(), meson.project_build_root(),
          sanitized],
  depends : [librdsph], suite : 'unit', protocol : 'tap', timeout : 120)
test('hostile-outputs', find_program('sh'),
  args : [files('hostile_outputs_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'input', protocol : 'tap', env : test_env,
  timeout : 120)
# the Python package over the C API, with Debian's python3
py_env = environment()
py_env.set('PYTHONPATH', meson.project_source_root() / 'tools' / 'python')
py_env.set('RDSPH_LIBRARY', librdsph.full_path())
py_env.set('RDSPH_PLUGIN_PATH', plugin_build_dir)
py_env.set('RDSPH_TEST_BUILD', sanitized)
test('python-api', find_program('/usr/bin/python3', required : false),
  args : [files('python_api_test.py'), meson.project_source_root() / 'cases', plugin_build_dir],
  depends : [librdsph, rdsph_exe] + plugin_targets, suite : 'unit', protocol : 'tap',
  env : py_env, timeout : 180)
test('series', find_program('sh'),
  args : [files('series_test.sh'), rdsph_exe.full_path(), meson.project_source_root() / 'cases'],
  depends : plugin_targets + [rdsph_exe], suite : 'unit', protocol : 'tap', env : test_env,
  timeout : 180)
