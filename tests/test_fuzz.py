# SPDX-License-Identifier: GPL-2.0-or-later
"""Fuzzing the scene-file reader with libFuzzer (clang): the stored corpus
runs as a regression test, then a short fresh fuzzing run."""
import glob
import os
import shutil
import subprocess

import pytest

import relib

FUZZ = os.path.join(relib.ROOT, "tests", "fuzz")
SECONDS = int(os.environ.get("BI_CLOUDS_FUZZ_SECONDS", "20"))


@pytest.fixture(scope="module")
def fuzzer(tmp_path_factory):
    if not shutil.which("clang"):
        pytest.skip("clang is not installed (tools/bootstrap installs it)")
    exe = str(tmp_path_factory.mktemp("fuzz") / "fuzz_scenefile")
    src = sorted(glob.glob(os.path.join(relib.ROOT, "source", "render", "intern", "source", "*.c")))
    cmd = ["clang", "-std=c11", "-D_GNU_SOURCE", "-g", "-O1", "-fsanitize=fuzzer,address,undefined",
           "-fno-sanitize-recover=undefined",
           "-I", os.path.join(relib.ROOT, "source", "render", "extern", "include"),
           "-I", os.path.join(relib.ROOT, "source", "render", "intern", "include"),
           "-I", "/usr/include/OpenEXR", os.path.join(FUZZ, "fuzz_scenefile.c")] + src + [
           "-o", exe, "-lembree3", "-lOpenEXRCore", "-lpng", "-ljansson", "-lm", "-lpthread"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=600)
    return exe


def test_corpus_regression(fuzzer):
    files = sorted(glob.glob(os.path.join(FUZZ, "corpus", "*")))
    assert len(files) >= 5
    p = subprocess.run([fuzzer] + files, capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1"))
    assert p.returncode == 0, p.stderr[-3000:]


def test_fresh_fuzzing_run(fuzzer, tmp_path):
    work = tmp_path / "corpus"
    shutil.copytree(os.path.join(FUZZ, "corpus"), work)
    p = subprocess.run([fuzzer, str(work), f"-max_total_time={SECONDS}", "-max_len=4096",
                        "-rss_limit_mb=2048", "-timeout=10"],
                       capture_output=True, text=True, timeout=SECONDS + 300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
