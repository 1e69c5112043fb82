# tools/bench: built, not installed; run by hand (build/tools/rdsph-bench).
executable('rdsph-bench', 'bench.c', dependencies : rdsph_dep,
  include_directories : include_directories('../core'))

# the pictures of rdsph compare, installed beside the data rdsph reads
install_data('compare-plot', install_dir : get_option('datadir') / 'rdsph',
  install_mode : 'rwxr-xr-x')

# the Python package behind `rdsph plot`, and rdsph.read for users' scripts
install_data('python/rdsph/__init__.py', 'python/rdsph/plot.py', 'python/rdsph/figures.py',
  'python/rdsph/api.py', 'python/rdsph/_lib.py',
  install_dir : get_option('datadir') / 'rdsph' / 'python' / 'rdsph')

# shell completion; the manual page made from the help texts
install_data('rdsph.bash-completion', rename : 'rdsph',
  install_dir : get_option('datadir') / 'bash-completion' / 'completions')
custom_target('rdsph.1', output : 'rdsph.1', command : [rdsph_exe, 'help', '--man'],
  capture : true, build_by_default : true, install : true,
  install_dir : get_option('mandir') / 'man1')
