subdir('rdsph')
