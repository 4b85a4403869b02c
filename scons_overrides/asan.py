# AddressSanitizer + UndefinedBehaviorSanitizer, for the test suite.
san = ['-fsanitize=address,undefined', '-fno-omit-frame-pointer', '-fno-sanitize-recover=undefined']
env.Append(CCFLAGS=['-O1', '-g'] + san, LINKFLAGS=san)
