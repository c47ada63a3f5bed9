project('seqmorph', 'c',
  version: '0.1.0',
  license: 'GPL-3.0-or-later',
  meson_version: '>=1.0',
  default_options: ['c_std=c11', 'buildtype=release', 'warning_level=2', 'b_ndebug=if-release'])

# errno is never read; without it sqrt and friends compile to instructions.
add_project_arguments('-fno-math-errno', language: 'c')

cc = meson.get_compiler('c')
py = import('python').find_installation(get_option('python'), pure: false)

math = cc.find_library('m', required: false)
openmp = dependency('openmp', required: false)

# CBLAS: OpenBLAS where there is one, else the reference BLAS (both export cblas_*).
blas = dependency('openblas', required: false)
if not blas.found()
  blas = dependency('blas')
endif

# SuiteSparse 7 ships pkg-config files; Debian 12's 5.12 does not, and keeps
# its headers in include/suitesparse/.
cholmod = dependency('cholmod', required: false)
umfpack = dependency('umfpack', required: false)
klu = dependency('klu', required: false)
if not cholmod.found() or not umfpack.found() or not klu.found()
  suitesparse_args = []
  foreach dir : ['/usr/include/suitesparse', '/usr/local/include/suitesparse']
    if suitesparse_args.length() == 0 and cc.has_header('cholmod.h', args: '-I' + dir)
      suitesparse_args = ['-I' + dir]
    endif
  endforeach
  cholmod = declare_dependency(dependencies: cc.find_library('cholmod'), compile_args: suitesparse_args)
  umfpack = declare_dependency(dependencies: cc.find_library('umfpack'), compile_args: suitesparse_args)
  klu = declare_dependency(dependencies: cc.find_library('klu'), compile_args: suitesparse_args)
endif

threads = dependency('threads')

kernel_deps = [math, openmp, threads, blas, cholmod, umfpack, klu]

libseqmorph = static_library('seqmorph',
  'csrc/status.c',
  'csrc/validate.c',
  'csrc/edge_table.c',
  'csrc/mvc.c',
  'csrc/cage_deform.c',
  'csrc/winding.c',
  'csrc/rays.c',
  'csrc/closest.c',
  'csrc/components.c',
  'csrc/face_edges.c',
  'csrc/faces_around.c',
  'csrc/normals.c',
  'csrc/barycentric.c',
  'csrc/boundary.c',
  'csrc/vertex_graph.c',
  'csrc/surface_distance.c',
  'csrc/fold_depths.c',
  'csrc/placement.c',
  'csrc/polylines.c',
  'csrc/edge_strain.c',
  'csrc/plane_cut.c',
  'csrc/untangle.c',
  'csrc/timewarp.c',
  'csrc/svd3.c',
  'csrc/feature_normals.c',
  'csrc/sparse_rows.c',
  'csrc/sparse_cholesky.c',
  'csrc/sparse_lu.c',
  'csrc/threads.c',
  # No kernel reads errno; without it sqrt() is one instruction, which
  # the vectorised MVC lanes need.
  c_args: ['-fno-math-errno'],
  dependencies: kernel_deps,
  pic: true)

libseqmorph_dep = declare_dependency(
  link_with: libseqmorph,
  include_directories: include_directories('csrc'),
  dependencies: kernel_deps)

# The extension targets the stable ABI of Python 3.11 (buffer protocol
# included). meson < 1.3 has no limited_api keyword, so the module is built
# as a plain shared module with the abi3 suffix that every CPython >= 3.11
# imports.
shared_module('_core', 'csrc/module.c',
  name_prefix: '',
  name_suffix: 'abi3.so',
  c_args: ['-DPy_LIMITED_API=0x030B0000'],
  dependencies: [libseqmorph_dep, py.dependency()],
  install: true,
  install_dir: py.get_install_dir() / 'seqmorph')

# Every Python file of the package, each installed at its own path
# (scripts/package_addon.py reads this list too).
py.install_sources(
  'seqmorph/__init__.py',
  'seqmorph/__main__.py',
  'seqmorph/_allocator.py',
  'seqmorph/_arrays.py',
  'seqmorph/_memory.py',
  'seqmorph/cage/__init__.py',
  'seqmorph/cage/binding.py',
  'seqmorph/cage/build.py',
  'seqmorph/cage/enclosure.py',
  'seqmorph/cage/fitting.py',
  'seqmorph/cage/limb_roots.py',
  'seqmorph/cage/segmentation.py',
  'seqmorph/cage/store.py',
  'seqmorph/cage/weights.py',
  'seqmorph/cli.py',
  'seqmorph/correspondence/__init__.py',
  'seqmorph/correspondence/fitting_system.py',
  'seqmorph/correspondence/parameterization.py',
  'seqmorph/correspondence/refinement.py',
  'seqmorph/correspondence/snapping.py',
  'seqmorph/correspondence/unfolding.py',
  'seqmorph/correspondence/xparam.py',
  'seqmorph/errors.py',
  'seqmorph/geometry/__init__.py',
  'seqmorph/geometry/cross_section.py',
  'seqmorph/geometry/hull.py',
  'seqmorph/geometry/kernels.py',
  'seqmorph/geometry/pseudo_normals.py',
  'seqmorph/geometry/rotations.py',
  'seqmorph/geometry/shapes.py',
  'seqmorph/geometry/similarity.py',
  'seqmorph/geometry/sparse.py',
  'seqmorph/geometry/stretch_guard.py',
  'seqmorph/geometry/surface_distance.py',
  'seqmorph/geometry/surface_nets.py',
  'seqmorph/geometry/triangles.py',
  'seqmorph/geometry/weld.py',
  'seqmorph/io/__init__.py',
  'seqmorph/io/atomic.py',
  'seqmorph/io/cache_file.py',
  'seqmorph/io/obj.py',
  'seqmorph/io/pointcache.py',
  'seqmorph/io/sequence.py',
  'seqmorph/morph.py',
  'seqmorph/motion/__init__.py',
  'seqmorph/motion/blend.py',
  'seqmorph/motion/fidelity.py',
  'seqmorph/motion/motion.py',
  'seqmorph/motion/placement.py',
  'seqmorph/motion/seating.py',
  'seqmorph/motion/timewarp.py',
  'seqmorph/skeleton/__init__.py',
  'seqmorph/skeleton/armature.py',
  'seqmorph/skeleton/frames.py',
  'seqmorph/skeleton/joints.py',
  'seqmorph/skeleton/pairing.py',
  'seqmorph/skeleton/rig.py',
  'seqmorph/skeleton/standard.py',
  'seqmorph/skeleton/up_axis.py',
  'seqmorph/synthetic/__init__.py',
  'seqmorph/synthetic/bipeds.py',
  'seqmorph/synthetic/bodies.py',
  'seqmorph/synthetic/bone_names.py',
  'seqmorph/synthetic/chains.py',
  'seqmorph/synthetic/gaits.py',
  'seqmorph/synthetic/quadrupeds.py',
  'seqmorph/transfer.py',
  preserve_path: true)

subdir('csrc/tests')
