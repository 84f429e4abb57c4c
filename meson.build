project('hmicro', 'c', 'fortran',
  version: '0.1.0',
  license: 'MIT',
  meson_version: '>= 1.1.0',
  default_options: [
    'buildtype=release',
    'b_ndebug=if-release',
    'warning_level=2',        # -Wall -Wextra
    'fortran_std=f2008',
    'c_std=c11',
  ],
)

fc = meson.get_compiler('fortran')
cc = meson.get_compiler('c')
py = import('python').find_installation(pure: false)
py_dep = py.dependency()

# ------------------------------------------------------------------ flags ----
arch_args = []
tune = ''
march = get_option('march')
if march == 'auto'
  # The widest x86-64 level the build machine runs (the package is built where it is used):
  # x86-64-v4 (AVX-512) or x86-64-v3 (AVX2, FMA; x86 CPUs since about 2013) when available,
  # else x86-64-v2; tuned for the build machine's CPU (-mtune=native: instruction choice and
  # scheduling only, the code runs on any CPU of that level). Measured on an AVX-512 machine
  # (benchmarks/bench_kernel.py): x86-64-v4 with the default tuning is no faster than v3,
  # tuned it is 9 % faster. For a venv shared with older machines pass -Dmarch=x86-64-v2.
  march = ''
  if host_machine.cpu_family() == 'x86_64'
    march = 'x86-64-v2'
    foreach level : ['x86-64-v4', 'x86-64-v3']
      runs = cc.run('int main(void) { __builtin_cpu_init(); return __builtin_cpu_supports("' + level + '") ? 0 : 1; }',
                    name: 'the build machine runs ' + level + ' code')
      if runs.compiled() and runs.returncode() == 0 and fc.has_argument('-march=' + level)
        march = level
        break
      endif
    endforeach
    if fc.has_argument('-mtune=native') and cc.has_argument('-mtune=native')
      tune = 'native'
    endif
  endif
endif
if march != '' and host_machine.cpu_family() == 'x86_64'
  if fc.has_argument('-march=' + march) and cc.has_argument('-march=' + march)
    arch_args += ['-march=' + march]
    if tune != ''
      arch_args += ['-mtune=' + tune]
    endif
  else
    warning('compiler does not accept -march=' + march + '; ignoring')
  endif
endif
message('instruction set: ' + (march == '' ? 'compiler default' : march) + (tune == '' ? '' : ', tuned for this CPU'))

# The UMAT argument list is fixed by Abaqus, most dummies are unused; exact float
# comparisons in the kernel are deliberate (flags, exact zero tests).
core_fflags = arch_args + fc.get_supported_arguments(
  '-fno-semantic-interposition',   # let -fPIC code inline and call its own routines directly
  '-fstack-arrays',                # array temporaries on the stack: no malloc in the hot path
  '-Wno-unused-dummy-argument',
  '-Wno-compare-reals',
  '-Wimplicit-interface',
  '-frecursive',            # locals on the stack: re-entrant under host threads (CalculiX, C)
)
f2py_cflags = arch_args + cc.get_supported_arguments(
  '-Wno-unused-parameter',
  '-Wno-unused-function',
  '-Wno-missing-field-initializers',
  '-Wno-cast-function-type',
  '-Wno-misleading-indentation',
  '-Wno-stringop-truncation',
) + ['-DNPY_NO_DEPRECATED_API=NPY_1_9_API_VERSION']

# ------------------------------------------------------- numpy / f2py incs ---
# Relative paths: meson refuses absolute include dirs inside the source tree
# (a venv inside the project with --no-build-isolation).
np_dirs = run_command(py, ['-c', '''
import os, numpy, numpy.f2py
for p in (numpy.get_include(), numpy.f2py.get_include()):
    try:
        p = os.path.relpath(p)
    except ValueError:
        pass
    print(p)
'''], check: true).stdout().strip().split('\n')
inc_np = include_directories(np_dirs[0], np_dirs[1])
fortranobject_c = files(np_dirs[1] / 'fortranobject.c')

# ------------------------------------------ the Fortran kernel (built once) ---
kernel_sources = files(
  # core/: kinds, status codes, text of numbers, tensor maths, sub-stepping
  'fortran/core/hm_kinds.f90',
  'fortran/core/hm_status.f90',
  'fortran/core/hm_text.f90',
  'fortran/core/hm_tensor.f90',
  'fortran/core/hm_substep.f90',
  # rules/: the direction rules on the circle and on the half sphere
  'fortran/rules/hm_circle.f90',
  'fortran/rules/hm_sphere.f90',
  # material/: the checks every model shares and the model contract
  'fortran/material/hm_checks.f90',
  'fortran/material/hm_contract.f90',
  # models/: one folder per model (props, state, physics, the contract's type)
  'fortran/models/elastic/elas_model.f90',
  'fortran/models/hmodel/hmod_props.f90',
  'fortran/models/hmodel/hmod_state.f90',
  'fortran/models/hmodel/hmod_hexagon.f90',
  'fortran/models/hmodel/hmod_physics.f90',
  'fortran/models/hmodel/hmod_model.f90',
  'fortran/models/microdir/mdir_props.f90',
  'fortran/models/microdir/mdir_state.f90',
  'fortran/models/microdir/mdir_contact.f90',
  'fortran/models/microdir/mdir_physics.f90',
  'fortran/models/microdir/mdir_model.f90',
  # material/: the registry (the one entry of every boundary)
  'fortran/material/hm_material.f90',
  # abi/: the thin translation layers (UMAT, C); driver/: mixed control of a point
  'fortran/abi/hm_umat.f90',
  'fortran/abi/umat.f90',
  'fortran/abi/hm_capi.f90',
  'fortran/driver/hm_pointdriver.f90',
)
pkg_dir = py.get_install_dir() / 'hmicro'
# Installed too (hmicro/libhmcore.a): `hmicro calculix build` links it into ccx.
# The PLAXIS-format UDSM entry: in the library, not in the Abaqus single-file source.
udsm_sources = files('fortran/abi/hm_udsm.f90')
hm_core_lib = static_library('hmcore',
  kernel_sources + udsm_sources,
  pic: true,
  fortran_args: core_fflags,
  install: true,
  install_dir: pkg_dir,
)

# ------------------------------------------------- f2py extension module -----
kernel_c = custom_target('_kernel_f2py',
  input: ['fortran/abi/hm_f2py.f90', 'fortran/abi/hm.f2cmap'],
  output: ['_kernelmodule.c', '_kernel-f2pywrappers.f'],
  command: [py, '-m', 'numpy.f2py', '@INPUT0@',
            '-m', '_kernel', '--lower',
            '--f2cmap', '@INPUT1@',     # real(wp) -> double (the default would be float)
            '--build-dir', '@OUTDIR@'],
)

py.extension_module('_kernel',
  kernel_c,
  'fortran/abi/hm_f2py.f90',
  fortranobject_c,
  include_directories: inc_np,
  c_args: f2py_cflags,
  fortran_args: core_fflags,
  link_with: hm_core_lib,
  dependencies: py_dep,
  link_language: 'fortran',
  subdir: 'hmicro',
  install: true,
)

# ----------------------- hmicro._point: the compiled entry of a material point -----
# A small CPython extension in C (python/hmicro/_point.c) over the bind(C) entry hmicro_update:
# MaterialPoint's calls without f2py's argument parsing, and points whose arrays live in
# memory the extension owns (MaterialPoint.compiled()). NumPy's C API for the array checks.
py.extension_module('_point',
  'python/hmicro/_point.c',
  include_directories: [inc_np, include_directories('include')],
  c_args: arch_args + ['-DNPY_NO_DEPRECATED_API=NPY_1_9_API_VERSION'],
  link_with: hm_core_lib,
  dependencies: py_dep,
  link_language: 'fortran',
  subdir: 'hmicro',
  install: true,
)

# ------------------- test-only module hmicro._testing (-Dtesting=true) -------
# Benchmark loops, the plain explicit speed references (fortran/testing/hm_reference.f90) and test
# hooks: compiled with the kernel's flags in the same build, never part of the kernel library.
if get_option('testing')
  testing_c = custom_target('_testing_f2py',
    input: ['fortran/testing/hm_f2py_testing.f90', 'fortran/abi/hm.f2cmap'],
    output: ['_testingmodule.c', '_testing-f2pywrappers.f'],
    command: [py, '-m', 'numpy.f2py', '@INPUT0@',
              '-m', '_testing', '--lower',
              '--f2cmap', '@INPUT1@',
              '--build-dir', '@OUTDIR@'],
  )
  py.extension_module('_testing',
    testing_c,
    'fortran/testing/hm_reference.f90',
    'fortran/testing/hm_testing.f90',
    'fortran/testing/hm_f2py_testing.f90',
    fortranobject_c,
    include_directories: inc_np,
    c_args: f2py_cflags,
    fortran_args: core_fflags,
    link_with: hm_core_lib,
    dependencies: py_dep,
    link_language: 'fortran',
    subdir: 'hmicro',
    install: true,
  )
endif

# ------------------------- shared library for FE hosts (umat_, hmicro_umat) ---
# The PLAXIS-format UDSM (fortran/abi/hm_udsm.f90) is exported from the same library. gfortran
# defines its lower-case names (Kratos: user_mod, getparamcount, getstatevarcount); the
# spellings PLAXIS looks up are linker aliases (gfortran refuses binding labels that differ
# only in case).
udsm_alias_args = []
if host_machine.system() != 'darwin'
  foreach pair : [['User_Mod', 'user_mod'], ['USER_MOD', 'user_mod'], ['User_mod', 'user_mod'],
                  ['GetParamCount', 'getparamcount'], ['GETPARAMCOUNT', 'getparamcount'],
                  ['GetStateVarCount', 'getstatevarcount'], ['GETSTATEVARCOUNT', 'getstatevarcount'],
                  ['GetModelCount', 'getmodelcount'], ['GETMODELCOUNT', 'getmodelcount'],
                  ['GetModelName', 'getmodelname'], ['GETMODELNAME', 'getmodelname'],
                  ['GetParamName', 'getparamname'], ['GETPARAMNAME', 'getparamname'],
                  ['GetParamUnit', 'getparamunit'], ['GETPARAMUNIT', 'getparamunit'],
                  ['GetStateVarName', 'getstatevarname'], ['GETSTATEVARNAME', 'getstatevarname'],
                  ['GetStateVarUnit', 'getstatevarunit'], ['GETSTATEVARUNIT', 'getstatevarunit']]
    udsm_alias_args += ['-Wl,--defsym,' + pair[0] + '=' + pair[1]]
  endforeach
endif
shared_library('hmicro_umat',
  link_whole: hm_core_lib,
  link_args: udsm_alias_args,
  link_language: 'fortran',
  name_prefix: 'lib',
  install: true,
  install_dir: pkg_dir,
)

# Kratos GeoMechanics: its UMAT laws pass the shear in Kratos' order (xy, yz, xz). This
# library's umat_ (fortran/abi/umat_kratos.f90) swaps 13/23 around the same kernel; the archive
# member with the standard umat_ is not pulled in (link_with, not link_whole).
shared_library('hmicro_kratos',
  'fortran/abi/umat_kratos.f90',
  fortran_args: core_fflags,
  link_with: hm_core_lib,
  link_language: 'fortran',
  name_prefix: 'lib',
  install: true,
  install_dir: pkg_dir,
)

# ------------------------------ C header, single-file Abaqus source ----------
install_data('include/hmicro.h', install_dir: pkg_dir / 'include')
custom_target('abaqus_single_file',
  input: ['tools/amalgamate.py'] + kernel_sources + files('fortran/abi/umat_abaqus.f90'),
  output: 'hmicro_umat_abaqus.f',
  command: [py, '@INPUT0@', '--output', '@OUTPUT@', '--version', meson.project_version(), '@INPUT@'],
  install: true,
  install_dir: pkg_dir / 'abaqus',
)

# ------------------------------------------------------------ Python code ----
# every .py under python/hmicro (and its sub-packages) is installed
install_subdir('python/hmicro',
  install_dir: py.get_install_dir(),
  exclude_directories: ['__pycache__'],
  exclude_files: ['_point.c'],       # compiled above into hmicro._point
)
