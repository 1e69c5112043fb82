# tools/bench: built, not installed; run by hand (build/tools/rdsph-bench).
executable('rdsph-bench', 'bench.c', dependencies : rdsph_dep,
  include_directories : include_directories('../core'))
