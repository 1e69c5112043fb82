# rdsph test suites.  Tests find plugins through the build tree
# (RDSPH_PLUGIN_PATH), never the installed tree.
test_env = environment()
test_env.set('RDSPH_PLUGIN_PATH', plugin_build_dir)
test_env.set('RDSPH_TEMPLATE', meson.project_source_root() / 'plugins' / 'template.c')
test_env.set('OMP_NUM_THREADS', '2')
test_inc = include_directories('.', '../core')

unit_ref = executable('unit_reference', 'unit_reference.c',
  dependencies : rdsph_dep, include_directories : test_inc)
test('reference', unit_ref, suite : 'unit', protocol : 'tap', env : test_env)
