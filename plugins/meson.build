# One reaction model per file, each a shared module that imports nothing
# from the core and exports only its entry symbol.
shipped_plugins = ['noflux', 'neumann', 'robin', 'langmuir', 'competitive_langmuir',
  'langmuir_hinshelwood', 'eley_rideal', 'deposition', 'chromium_poisoning', 'first_order',
  'bimolecular']
plugin_targets = []
foreach p : shipped_plugins
  plugin_targets += shared_module(p, p + '.c',
    name_prefix : '',
    include_directories : incdir,
    dependencies : [m],
    gnu_symbol_visibility : 'hidden',
    install : true,
    install_dir : plugindir)
endforeach
plugin_build_dir = meson.current_build_dir()
install_data('template.c', 'template_wall.c', 'template_bulk.c',
  install_dir : get_option('datadir') / 'rdsph')
