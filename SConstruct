# BI Clouds build (SCons).  Usage:
#   scons                      release build into build/release
#   scons variant=debug        debug build (-O0 -g) into build/debug
#   scons variant=asan         AddressSanitizer + UBSan into build/asan
#   scons variant=clang-ubsan  clang, ASan + UBSan with float-cast-overflow, and the
#                              libFuzzer targets (bin/fuzz_*) into build/clang-ubsan
#   scons -j2 variant=...      parallel
# Each variant is a file in scons_overrides/ that adjusts the environment.
# Outputs (build/<variant>/):
#   lib/libbiclouds.so   the render library loaded by the Blender add-on
#   lib/libbiclouds.a    the same as a static library (linked into the tools)
#   bin/biclouds         the command line renderer
#   bin/test_*           C test programs (driven by pytest in tests/)
import os

vars = Variables(None, ARGUMENTS)
vars.Add(EnumVariable('variant', 'build variant', 'release',
                      allowed_values=[f[:-3] for f in sorted(os.listdir('scons_overrides'))
                                      if f.endswith('.py')]))
env = Environment(variables=vars, ENV=os.environ)
Help(vars.GenerateHelpText(env))

env.Replace(CC=os.environ.get('CC', 'gcc'))
env.Append(CFLAGS=['-std=c11'])
env.Append(CCFLAGS=['-Wall', '-Wextra', '-Wno-unused-parameter', '-Wno-missing-field-initializers',
                    '-fPIC', '-pthread', '-D_GNU_SOURCE'],
           CPPPATH=['#source/render/extern/include', '#source/render/intern/include'],
           LINKFLAGS=['-pthread'])

variant = env['variant']
with open(os.path.join('scons_overrides', variant + '.py')) as f:
    exec(f.read(), {'env': env})

build = os.path.join('build', variant)
env['BUILD'] = build
env.Append(LIBS=['embree3', 'OpenEXRCore', 'png', 'jansson', 'openvdb', 'tbb', 'Imath-3_1', 'stdc++', 'm'],
           CPPPATH=['/usr/include/OpenEXR'])
# the C++ of voxel_vdb.cc (OpenVDB 10 needs C++17); Debian ships no openvdb.pc
env.Replace(CXX=os.environ.get('CXX', 'clang++' if env['CC'] == 'clang' else 'g++'))
env.Append(CXXFLAGS=['-std=c++17'])
# the library holds C++, so programs and the shared library link with the C++ driver:
# clang's UBSan then links its C++ runtime too (the vptr checks of voxel_vdb.cc)
env.Replace(LINK='$CXX', SHLINK='$CXX')
# programs keep the OpenVDB template code of libbiclouds.a to themselves: exported,
# it interposed libopenvdb's own and openvdb::initialize() crashed in the CLI
# (RegisterGrid, any OpenVDB scene; the shared library hides it by exports.map).
# Only libbiclouds.a: hiding every archive's symbols (ALL) hid the sanitizer
# runtimes' operator new/delete too, and libFuzzer's targets aborted (bad-free)
env.Append(LINKFLAGS=['-Wl,--exclude-libs,libbiclouds.a'])

Export('env')
SConscript('source/SConscript', variant_dir=build + '/source', duplicate=0)
SConscript('tests/c/SConscript', variant_dir=build + '/tests', duplicate=0)
if env.get('FUZZ'):
    SConscript('tests/fuzz/SConscript', variant_dir=build + '/fuzz', duplicate=0)
