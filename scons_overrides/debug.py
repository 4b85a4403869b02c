# Debug build: no optimisation, assertions on.
env.Append(CCFLAGS=['-O0', '-g3'])
