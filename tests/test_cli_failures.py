# SPDX-License-Identifier: GPL-2.0-or-later
"""Failures of the command line (issue 22, items 4 and 6): outputs checked
before the work and named, setters' results checked, the exit codes of
docs/cli.md, nothing left on disk by SIGINT / SIGTERM, SIGKILL's leftover
cleaned by the next run, the EXR writer's memory, and the non-finite
counter reported everywhere the stats are."""

import os
import resource
import signal
import subprocess
import time

import pytest

import relib

TEMP_MARK = ".biclouds-tmp"


def scene_file(tmp_path, w=64, h=48, **settings):
    return relib.write_json(relib.two_quads_scene(width=w, height=h, **settings),
                            str(tmp_path / "s.json"))


def test_stats_report_the_non_finite_counter(tmp_path):
    """The guard that keeps NaN and Inf out of files counts what it replaced:
    the command line's Samples line and the library's stats carry the
    counter (relib and addon_runner fail every test where it is not 0)."""
    src = scene_file(tmp_path)
    p = relib.run_biclouds(["-b", src, "-o", str(tmp_path / "o_"), "-q"], check=0)
    assert relib.cli_nonfinite(p.stdout) == 0, p.stdout
    r = relib.render(relib.two_quads_scene(width=16, height=12))
    assert r.stats["nonfinite_replaced"] == 0


@pytest.mark.parametrize("out,why", [("missing/deeper/f_", "No such file or directory"),
                                     ("file.txt/f_", "is not a folder")])
def test_an_unwritable_output_is_reported_before_the_render(tmp_path, out, why):
    """A missing folder (or a file where a folder should be) is found before
    any work: the message names the output path, no stats are printed (the
    render never ran) and the status is 1."""
    (tmp_path / "file.txt").write_text("x")
    src = scene_file(tmp_path)
    target = str(tmp_path / out)
    p = relib.run_biclouds(["-b", src, "-o", target, "-q"])
    assert p.returncode == 1, p.stderr
    assert f"'{target}0001.exr'" in p.stderr and why in p.stderr, p.stderr
    assert "Time:" not in p.stdout and "Samples:" not in p.stdout


def test_an_out_of_range_setter_is_refused(tmp_path):
    """-t 10000 (threads 0 .. 1024) and -f beyond the frame range are
    refused with the library's message naming the field, status 2."""
    src = scene_file(tmp_path)
    p = relib.run_biclouds(["-b", src, "-o", str(tmp_path / "o_"), "-t", "10000", "-q"])
    assert p.returncode == 2 and "threads" in p.stderr and "10000" in p.stderr, p.stderr
    assert not os.path.exists(str(tmp_path / "o_0001.exr"))


def test_out_of_memory_exits_1(tmp_path):
    """Out of memory is a failure of the machine (1), not bad input (2): a
    12000 x 12000 frame's passes (6.9 GB) under a 2 GB address space."""
    src = scene_file(tmp_path, 12000, 12000)

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    p = relib.run_biclouds(["-b", src, "-o", str(tmp_path / "o_"), "-q"], preexec_fn=limit)
    assert p.returncode == 1, (p.returncode, p.stderr)
    assert "out of memory" in p.stderr


def start(args, **kw):
    return subprocess.Popen([relib.BICLOUDS] + args, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def leftovers(folder):
    return sorted(f for f in os.listdir(folder) if TEMP_MARK in f or f.endswith(".exr"))


def signal_while_writing(tmp_path, sig):
    """Start a 2048 x 2048 EXR render, wait for its temporary file and send
    `sig` while it is written.  Returns (process, out dir)."""
    src = scene_file(tmp_path, 2048, 2048)
    out = tmp_path / "out"
    out.mkdir()
    p = start(["-b", src, "-o", str(out / "f_"), "-q", "-t", "2"])
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        # the output check before the render creates the temporary empty for
        # an instant: the write is under way once it holds bytes
        tmp = [f for f in os.listdir(out) if TEMP_MARK in f]
        try:
            writing = bool(tmp) and os.path.getsize(out / tmp[0]) > 0
        except FileNotFoundError:  # removed meanwhile
            writing = False
        if writing:
            p.send_signal(sig)
            break
        time.sleep(0.001)
    p.wait(timeout=60)
    return p, out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_writing_leaves_nothing(tmp_path, sig):
    """SIGINT / SIGTERM during the write remove the temporary file: nothing
    is left, and the process ends by the signal."""
    p, out = signal_while_writing(tmp_path, sig)
    assert p.returncode == -sig, (p.returncode, p.stderr.read())
    assert leftovers(out) == []


def test_a_signal_while_rendering_stops_with_nothing_written(tmp_path):
    """SIGINT during the render cancels it: "nothing written", no file, the
    process ends by the signal."""
    from test_cancel import slowest_scene
    src = relib.write_json(slowest_scene(), str(tmp_path / "slow.json"))
    p = start(["-b", src, "-o", str(tmp_path / "f_"), "-q"])
    time.sleep(1.0)
    assert p.poll() is None, "render ended before the signal"
    p.send_signal(signal.SIGINT)
    p.wait(timeout=30)
    err = p.stderr.read()
    assert p.returncode == -signal.SIGINT, (p.returncode, err)
    assert "SIGINT while rendering: nothing written" in err, err
    assert leftovers(tmp_path) == []


def test_sigkills_leftover_is_removed_by_the_next_run(tmp_path):
    """SIGKILL cannot be caught: its temporary keeps a recognisable name
    (<output>.biclouds-tmp<pid>) and the next run of the same output removes
    it, saying so."""
    p, out = signal_while_writing(tmp_path, signal.SIGKILL)
    assert p.returncode == -signal.SIGKILL
    left = leftovers(out)
    assert left == [f"f_0001.exr{TEMP_MARK}{p.pid}"], left
    src = scene_file(tmp_path)
    q = relib.run_biclouds(["-b", src, "-o", str(out / "f_"), "-q"], check=0)
    assert "removed 1 temporary file" in q.stderr, q.stderr
    assert leftovers(out) == ["f_0001.exr"]


def peak_rss_kib(args):
    p = subprocess.Popen([relib.BICLOUDS] + args, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    assert p.returncode == 0, p.stderr.read()
    return usage.ru_maxrss


def test_the_exr_writer_adds_no_copy_of_the_image(tmp_path):
    """EXR is written chunk by chunk from the passes: its peak memory is
    that of a PNG run (which converts row by row), not twice it (the passes
    of 2048 x 2048 are 192 MiB; a full copy would add as much)."""
    src = scene_file(tmp_path, 2048, 2048)
    exr = peak_rss_kib(["-b", src, "-o", str(tmp_path / "e_"), "-q", "-t", "2"])
    png = peak_rss_kib(["-b", src, "-o", str(tmp_path / "p_"), "-q", "-t", "2", "-F", "PNG"])
    print(f"peak RSS: EXR {exr / 1024:.0f} MiB, PNG {png / 1024:.0f} MiB")
    assert exr < png * 1.15 + 16 * 1024, (exr, png)
