install_headers('rdsph/model.h', 'rdsph/rdsph.h', subdir : 'rdsph')
