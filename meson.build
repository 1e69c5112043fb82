project('rdsph', 'c',
  version : '0.1.0',
  # rdsph's code is MIT; linked with GSL (GPL-3.0-or-later) a binary is
  # distributed under the GPL's terms (MIT is GPL-compatible).  README.md.
  license : 'MIT',
  meson_version : '>=1.0.0',
  default_options : ['c_std=c11', 'warning_level=3', 'werror=true',
                     'buildtype=release', 'b_ndebug=if-release',
                     'pkgconfig.relocatable=true'])

cc = meson.get_compiler('c')

# Every dependency names the Debian package that provides it; tools/setup
# installs them all.
deps_info = [
  ['yaml-0.1', 'libyaml-dev'],
  ['gsl', 'libgsl-dev'],
  ['zlib', 'zlib1g-dev'],
]
deps = []
foreach d : deps_info
  dep = dependency(d[0], required : false)
  if not dep.found()
    error('rdsph needs @0@: install the Debian package @1@ (or run tools/setup as root)'.format(d[0], d[1]))
  endif
  deps += dep
endforeach
# Distributed runs (-Dmpi=enabled): Open MPI and the parallel HDF5 built
# with it.  The default build is serial and takes the serial HDF5 by name:
# with libhdf5-openmpi-dev installed too, Debian points the plain `hdf5`
# at the parallel one.
use_mpi = get_option('mpi')
if use_mpi.enabled()
  mpi = dependency('mpi', language : 'c', required : false)
  hdf5 = dependency('hdf5-openmpi', required : false)
  if not mpi.found() or not hdf5.found()
    error('-Dmpi=enabled needs Open MPI and the parallel HDF5: install the Debian packages libopenmpi-dev openmpi-bin libhdf5-openmpi-dev (or run tools/setup --mpi as root)')
  endif
  deps += [mpi, hdf5]
  add_project_arguments('-DRDSPH_MPI', language : 'c')
else
  hdf5 = dependency('hdf5-serial', required : false)
  if not hdf5.found()
    hdf5 = dependency('hdf5', required : false)
  endif
  if not hdf5.found()
    error('rdsph needs hdf5: install the Debian package libhdf5-dev (or run tools/setup as root)')
  endif
  deps += hdf5
endif
omp = dependency('openmp', required : false)
if not omp.found()
  error('rdsph needs OpenMP: install the Debian package libomp-dev (clang) or use gcc (or run tools/setup as root)')
endif
dl = dependency('dl', required : false)
if not dl.found()
  error('rdsph needs dlopen: install the Debian package libc6-dev')
endif
m = cc.find_library('m')
deps += [omp, dl, m]

plugindir = get_option('libdir') / 'rdsph' / 'plugins'
# installed plugin directory relative to the installed command (relocatable,
# so `meson install --destdir` trees work without environment variables)
plugin_reldir = '..' / plugindir

add_project_arguments('-D_POSIX_C_SOURCE=200809L', language : 'c')
# Messages are bounded buffers and truncating them is intended.
add_project_arguments(cc.get_supported_arguments('-Wno-format-truncation'), language : 'c')
# `omp simd` asks for vectorisation; under sanitizers clang cannot honour
# it and says so as a warning (-Wpass-failed), which werror would turn into
# a failed build at every optimised build type.  The request is a hint.
add_project_arguments(cc.get_supported_arguments('-Wno-pass-failed'), language : 'c')
# Fused multiply-add where the hardware has it (ISO C mode turns contraction
# off in gcc): the stencil sums are sequences of a*b+c.  Results stay
# bitwise independent of the thread count; they change with the build flags.
add_project_arguments(cc.get_supported_arguments('-ffp-contract=fast'), language : 'c')
# The stencil sweeps are vector code: built for this machine's CPU unless
# -Dnative=false (a binary for other CPUs; about 1.6x slower bulk diffusion).
if get_option('native')
  add_project_arguments(cc.get_supported_arguments('-march=native'), language : 'c')
endif
# The sweeps' eight-double vectors (rdsph_v8) pass through static inline
# helpers; without AVX-512 gcc notes that such a vector's return ABI
# differs between CPUs (-Wpsabi), which werror would turn into a failed
# -Dnative=false build.  No such function crosses a library boundary.
add_project_arguments(cc.get_supported_arguments('-Wno-psabi'), language : 'c')

incdir = include_directories('include')

subdir('include')
subdir('core')
subdir('plugins')
subdir('tests')
subdir('tools')

# what a user reads and starts from, installed with the command
install_data(files('README.md', 'docs/accuracy-cost.md', 'docs/case-format.md', 'docs/comparing-models.md',
                   'docs/method.md', 'docs/mechanisms.md', 'docs/api.md', 'docs/python.md', 'docs/distributed.md', 'docs/output-format.md', 'docs/performance.md', 'docs/performance-log.md',
                   'docs/plugins-json.md', 'docs/reliability.md', 'docs/stability.md',
                   'docs/validation.md', 'docs/writing-plugins.md'),
  install_dir : get_option('datadir') / 'doc' / 'rdsph')
install_subdir('docs/figures', install_dir : get_option('datadir') / 'doc' / 'rdsph')
install_subdir('cases', install_dir : get_option('datadir') / 'doc' / 'rdsph' / 'examples')
