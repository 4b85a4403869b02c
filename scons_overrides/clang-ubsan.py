# clang with AddressSanitizer + UBSan including float-cast-overflow (gcc's
# -fsanitize=undefined leaves float-to-int overflow out), every finding fatal.
# The library is also built with libFuzzer's coverage instrumentation
# (fuzzer-no-link: no runtime, no cost to speak of) so the fuzz targets in
# tests/fuzz (bin/fuzz_*, built only in this variant) can steer by it.
san = ['-fsanitize=address,undefined,float-cast-overflow', '-fno-sanitize-recover=all',
       '-fno-omit-frame-pointer']
env.Replace(CC='clang')
env.Append(CCFLAGS=['-O1', '-g', '-fsanitize=fuzzer-no-link'] + san, LINKFLAGS=san)
env['FUZZ'] = True
