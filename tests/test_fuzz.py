# SPDX-License-Identifier: GPL-2.0-or-later
"""Fuzzing with libFuzzer (clang), two targets built by the clang-ubsan variant
(ASan + UBSan with float-cast-overflow, tests/fuzz/SConscript):
  fuzz_scenefile  the scene-file reader and validation (corpus tests/fuzz/corpus);
  fuzz_render     read, validate, then a render of at most 8 x 8 pixels under a time
                  budget, aborting on a failure without a message or a non-finite value
                  in any pass (corpus tests/fuzz/corpus_render, made by
                  tests/fuzz/make_corpus_render.py).
Each stored corpus runs as a regression test, then a short fresh fuzzing run from a fixed
seed, bounded in time (BI_CLOUDS_FUZZ_SECONDS, BI_CLOUDS_FUZZ_RENDER_SECONDS).  A crash
leaves its input in tests/out/fuzz/ and shows it in the failure."""
import glob
import json
import os
import re
import shutil
import subprocess

import pytest

import relib

FUZZ = os.path.join(relib.ROOT, "tests", "fuzz")
ARTIFACTS = os.path.join(relib.OUT, "fuzz")
TARGETS = {
    "fuzz_scenefile": ("corpus", int(os.environ.get("BI_CLOUDS_FUZZ_SECONDS", "20"))),
    "fuzz_render": ("corpus_render", int(os.environ.get("BI_CLOUDS_FUZZ_RENDER_SECONDS", "40"))),
}
# Seconds one input may take before libFuzzer calls it a hang: renders cancel themselves
# after 1 s (fuzz_render.c), but the machine is shared, so the margin is wide.
UNIT_TIMEOUT = 60
SEED = 20081  # fixed: the same mutations every run (the thesis year, 2008, and 1)
MAX_LEN = 4096  # bytes of one input: a cube cloud with ten texture slots is 1.8 kB
ENV = dict(os.environ, ASAN_OPTIONS="detect_leaks=1",
           UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1")


@pytest.fixture(scope="module")
def bindir():
    if not shutil.which("clang"):
        pytest.skip("clang is not installed (tools/bootstrap installs it)")
    return relib.build_variant("clang-ubsan")


def _failure(p, prefix):
    """The fuzzer's report and the crashing input, as text."""
    msg = p.stderr[-4000:]
    m = re.search(r"Test unit written to (\S+)", p.stderr)
    if m and os.path.exists(m.group(1)):
        with open(m.group(1), "rb") as f:
            data = f.read()
        msg += f"\ncrashing input ({m.group(1)}, {len(data)} bytes):\n"
        msg += data[:4000].decode("utf-8", "backslashreplace")
    return msg


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_corpus_regression(bindir, target):
    files = sorted(glob.glob(os.path.join(FUZZ, TARGETS[target][0], "*")))
    assert len(files) >= 5
    p = subprocess.run([os.path.join(bindir, target)] + files, capture_output=True, text=True,
                       timeout=600, env=ENV)
    assert p.returncode == 0, p.stderr[-4000:]
    assert p.stderr.count("Executed ") == len(files), p.stderr[-4000:]


@pytest.mark.parametrize("target", sorted(TARGETS))
def test_fresh_fuzzing_run(bindir, target, tmp_path):
    corpus, seconds = TARGETS[target]
    work = tmp_path / "corpus"
    shutil.copytree(os.path.join(FUZZ, corpus), work)
    os.makedirs(ARTIFACTS, exist_ok=True)
    prefix = os.path.join(ARTIFACTS, target + "-")
    p = subprocess.run([os.path.join(bindir, target), str(work), f"-seed={SEED}",
                        f"-max_total_time={seconds}", f"-max_len={MAX_LEN}",
                        "-rss_limit_mb=2048", f"-timeout={UNIT_TIMEOUT}",
                        f"-artifact_prefix={prefix}", "-print_final_stats=1"],
                       capture_output=True, text=True, timeout=seconds + 300, cwd=tmp_path,
                       env=ENV)
    assert p.returncode == 0, _failure(p, prefix)
    runs = re.search(r"stat::number_of_executed_units:\s*(\d+)", p.stderr)
    print(target, "executed", runs.group(1) if runs else "?", "inputs in", seconds, "s")
    assert runs and int(runs.group(1)) > 0, p.stderr[-2000:]


def test_render_corpus_is_what_the_script_writes(tmp_path):
    """tests/fuzz/corpus_render holds exactly make_corpus_render.py's scenes."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "make_corpus_render", os.path.join(FUZZ, "make_corpus_render.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    made = mod.scenes()
    stored = sorted(os.path.basename(f)[:-5]
                    for f in glob.glob(os.path.join(FUZZ, "corpus_render", "*.json")))
    assert stored == sorted(made)
    for name, scene in made.items():
        with open(os.path.join(FUZZ, "corpus_render", name + ".json")) as f:
            assert json.load(f) == json.loads(json.dumps(scene)), name
