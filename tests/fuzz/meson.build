# Fuzz targets over the case loader and the image reader.  With -Dfuzz=true
# (clang) they are libFuzzer programs (.ci/run fuzzes each for 30 s); in
# every build they are also linked with replay.c and run over the saved
# regressions and the seed corpus, so a fixed crash stays fixed.
fuzz_targets = ['fuzz_case', 'fuzz_image']
# each target replays its own inputs: case files for the case loader,
# images for the image reader
corpus = {
  'fuzz_case' : [meson.project_source_root() / 'cases', meson.project_source_root() / 'tests' / 'input'],
  'fuzz_image' : [],
}
foreach t : fuzz_targets
  replay = executable(t + '_replay', t + '.c', 'replay.c', dependencies : rdsph_dep,
    include_directories : test_inc)
  test(t + '-regressions', replay,
    args : [meson.current_source_dir() / 'regressions' / t] + corpus[t],
    suite : 'input', protocol : 'tap', env : test_env, timeout : 300)
  if get_option('fuzz')
    executable(t, t + '.c', dependencies : rdsph_dep, include_directories : test_inc,
      c_args : ['-fsanitize=fuzzer'], link_args : ['-fsanitize=fuzzer'])
  endif
endforeach
