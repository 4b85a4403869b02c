# Optimised build (default): what users and benchmarks run.
env.Append(CCFLAGS=['-O3', '-g', '-ffp-contract=off'], CPPDEFINES=['NDEBUG'])
