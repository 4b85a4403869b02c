# SPDX-License-Identifier: GPL-2.0-or-later
"""Blender's window during a render (issue 17, item 4), in a real window under
Xvfb: a 0.25 s UI timer must tick no worse during a BI Clouds render than
during a Cycles render of the same scene in the same test run (ratios: the
machine is shared and slow), and Esc, a real key press through the X server,
must reach the engine and end the job within half a second (each step from
Esc to the job's end printed: print_cancel_steps).  tests/blender/addon_gui_render.py
is the Blender side.  BI_CLOUDS_UPDATE_DOCS=1 refreshes docs/render_window.png.
Item 6 (a tile write meeting a str): its cause, Blender 3.4.1 using Python's
allocator without the GIL in operators called inside a context override, is
shown by the last two tests under Python's debug allocator."""
import os
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402

TICK = 0.25        # the timer of addon_gui_render.py
RUN_SECONDS = 10   # rendering before Esc
SIZE = (1920, 1080)  # the resolution
ROUNDS = 2         # Cycles, BI Clouds, Cycles, BI Clouds: load changes over a run
# Noise allowance of the comparisons: two renders of one engine differ by
# about this much on the shared machine (docs/benchmarks.md).
NOISE = 1.25
# Esc to the engine's cancel: the bound.  Blender reads the key on
# its main thread, so a key pressed while the window redraws the render view
# (about a second with software GL on the loaded machine; the engine keeps
# that under a quarter of the time, engine.RESULT_UPDATE_IDLE_RATIO) waits
# for the redraw: the bound holds for the fastest run, every run stays within
# one redraw of it.
ESC_SEEN_SECONDS = 0.5
ESC_SEEN_WORST_SECONDS = 1.5
# Esc to the end of the job (the render_post handler): the bound.
# Measured step by step (print_cancel_steps, docs/benchmarks.md "Esc: where
# the time goes"): Blender's part after render() returns is a few ms; ours,
# the engine's cancel to render() returning, is the workers' stop (nice 10 on
# the loaded machine: up to a few tenths of a second when they wait for a
# time slice) and was also a clear of the whole frame's passes (0.1-0.15 s,
# now skipped: RenderSettings.clear_unfinished).
ESC_END_SECONDS = 0.5
# The engine's share of it: its cancel seen to render() returned.
ESC_ENGINE_SECONDS = 0.3
GUI_THREAD_NICE = 10     # engine.GUI_THREAD_NICE

needs_x = pytest.mark.skipif(shutil.which("xvfb-run") is None or shutil.which(R.BLENDER) is None,
                             reason="needs xvfb-run and blender")


def gui_render(tmp, blend, engine, shot=None):
    """One render in a window; the parsed GUI_* lines."""
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", R.BLENDER, "--factory-startup",
           "--addons", "bi_clouds", str(blend), "--python",
           os.path.join(R.BLENDER_DIR, "addon_gui_render.py"), "--", engine,
           str(SIZE[0]), str(SIZE[1]), str(RUN_SECONDS)] + ([str(shot)] if shot else [])
    p = subprocess.run(cmd, env=R.blender_env(tmp), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=400, cwd=str(tmp))
    out = p.stdout

    def one(prefix):
        lines = R.lines(out, prefix)
        assert lines, f"no {prefix!r} line ({engine}):\n{out[-3000:]}"
        return lines[0][len(prefix):].split()

    # every render here is the first of its Blender session at 1920x1080, the case
    # of the foreach_set error of issue 17 item 6 (1 render in ~26 before)
    assert "GUI_ERROR" not in out and "Traceback" not in out, out[-3000:]
    assert "BI_CLOUDS error" not in out, out[-3000:]
    for line in R.lines(out, "BI_CLOUDS: writing pass "):  # engine.set_pass_rect's retry
        print(f"{engine}: item 6 recurred and was retried: {line}")
    r = {"out": out, "ticks": [float(t) for t in one("GUI_TICKS")],
         "nice": [int(n) for n in one("GUI_NICE")]}
    for k in ("start", "esc", "end"):
        r[k] = float(one(f"GUI_{k.upper()} ")[0])
    handlers = [float(l.split()[2]) for l in R.lines(out, "GUI_HANDLER render_cancel") +
                R.lines(out, "GUI_HANDLER render_post")]
    assert handlers, out[-3000:]
    r["job_end"] = min(handlers)
    seen = R.lines(out, "BI_CLOUDS: cancel seen at ")
    r["seen"] = float(seen[0].split()[-1]) if seen else None
    ret = R.lines(out, "GUI_RENDER_RETURNED ")
    r["returned"] = float(ret[0].split()[1]) if ret else None
    # engine.CANCEL_STEPS: name, time pairs
    tl = R.lines(out, "BI_CLOUDS: cancel timeline ")
    words = tl[0].split()[3:] if tl else []
    r["timeline"] = {k: float(v) for k, v in zip(words[0::2], words[1::2])}
    pts = [r["start"]] + r["ticks"] + [r["esc"]]
    r["intervals"] = [b - a for a, b in zip(pts, pts[1:])]
    return r


def print_cancel_steps(runs):
    """Where Esc to the job's end goes, run by run: Esc to the engine's cancel
    (BI Clouds only), the engine's steps (engine.CANCEL_STEPS), render()
    returned, the render_post/render_cancel handler, the UI's first tick
    without the job (watch_end)."""
    for name, rr in runs.items():
        for r in rr:
            steps = [("seen", r["seen"])] + [
                (k, v) for k, v in r["timeline"].items() if k != "seen"] + [
                ("render() returned", r["returned"]), ("handler", r["job_end"]),
                ("UI saw the end", r["end"])]
            prev, parts = r["esc"], []
            for k, t in steps:
                if t is None:
                    continue
                parts.append(f"{k} +{t - prev:.3f}")
                prev = t
            print(f"{name} cancel steps from Esc: " + ", ".join(parts) +
                  f" (Esc to handler {r['job_end'] - r['esc']:.3f} s)")


def late_fraction(runs):
    """The share of the time the timer was late: sum of (interval - TICK)
    over all intervals, over the time they cover."""
    iv = [i for r in runs for i in r["intervals"]]
    return sum(max(0.0, i - TICK) for i in iv) / sum(iv)


def p90(runs):
    iv = sorted(i for r in runs for i in r["intervals"])
    return iv[int(0.9 * len(iv))]


@needs_x
def test_window_responsive_during_render_and_esc(tmp_path):
    blend = tmp_path / "empty.blend"  # opening a file skips the splash screen
    R.run(["-b", "--factory-startup", "--python-expr",
           f"import bpy; bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"], tmp_path)
    shot = tmp_path / "render_window.png"
    runs = {"CYCLES": [], "BI_CLOUDS": []}
    for k in range(ROUNDS):
        for engine in ("CYCLES", "BI_CLOUDS"):
            runs[engine].append(gui_render(tmp_path, blend, engine,
                                           shot if engine == "BI_CLOUDS" and k == 0 else None))
    cy, bi = runs["CYCLES"], runs["BI_CLOUDS"]
    print_cancel_steps(runs)
    for name, rr in runs.items():
        print(f"{name}: timer late {late_fraction(rr):.3f} of the time, interval p90 "
              f"{p90(rr):.3f} s, max {max(i for r in rr for i in r['intervals']):.3f} s, "
              f"Esc to job end " + ", ".join(f"{r['job_end'] - r['esc']:.3f}" for r in rr) + " s"
              + ("" if name == "CYCLES" else ", Esc to the engine's cancel " +
                 ", ".join(f"{r['seen'] - r['esc']:.3f}" for r in rr if r["seen"]) + " s"))
    for r in bi:
        assert R.lines(r["out"], "BI_CLOUDS: cancelled after"), r["out"][-3000:]
        # the tile workers run nicer than Blender's threads (RenderSettings.thread_nice)
        assert r["nice"].count(GUI_THREAD_NICE) >= 1, r["nice"]
        assert r["seen"] is not None, "the engine never saw Esc:\n" + r["out"][-3000:]
        assert r["seen"] - r["esc"] < ESC_SEEN_WORST_SECONDS, r["seen"] - r["esc"]
        assert r["returned"] - r["seen"] < ESC_ENGINE_SECONDS, r["returned"] - r["seen"]
        assert r["job_end"] - r["esc"] < ESC_END_SECONDS, r["job_end"] - r["esc"]
    assert min(r["seen"] - r["esc"] for r in bi) < ESC_SEEN_SECONDS, [
        r["seen"] - r["esc"] for r in bi]
    assert late_fraction(bi) <= NOISE * late_fraction(cy), (late_fraction(bi), late_fraction(cy))
    assert p90(bi) <= NOISE * p90(cy), (p90(bi), p90(cy))
    assert max(i for r in bi for i in r["intervals"]) <= NOISE * max(
        i for r in cy for i in r["intervals"])
    assert shot.exists()
    if os.environ.get("BI_CLOUDS_UPDATE_DOCS"):
        subprocess.run(["oiiotool", str(shot), "--resize", "50%", "-o",
                        os.path.join(R.REPO, "docs", "render_window.png")], check=True)


needs_blender = pytest.mark.skipif(shutil.which(R.BLENDER) is None, reason="needs blender")


@needs_blender
@pytest.mark.parametrize("retries", [0, 1])
def test_a_tile_write_that_meets_a_str_once_is_tried_again(tmp_path, retries):
    """Issue 17 item 6 forced (tests/blender/addon_write_retry.py): the first
    foreach_set of a tile meets a str, as the first-of-session render once did.
    With engine.WRITE_RETRIES (1) the tile is written all the same; with 0, as
    before, the render fails with the issue's message, which shows the forced
    case is the issue's."""
    _, out = R.script("addon_write_retry.py", tmp_path, retries)
    err = R.lines(out, "WRITE_ERROR ")[0]
    stored = dict(l.split()[1:3] for l in R.lines(out, "WRITE_STORED "))
    if retries:
        assert err == "WRITE_ERROR None", out[-3000:]
        assert stored == {"Combined": "True", "Depth": "True"}, stored
        assert "writing pass Combined failed once" in out
    else:
        assert ("descriptor 'foreach_set' for 'bpy_prop_array' objects doesn't apply "
                "to a 'str' object") in err, err
        assert stored["Combined"] == "False", stored


# Issue 17 item 6's cause (docs/design.md, "The add-on's result writes"): an
# operator called from Python inside a context override makes Blender 3.4.1's
# main thread use Python's allocator without the GIL while another thread's
# Python holds it.  Python's debug allocator (PYTHONMALLOC=debug, which
# Blender's Python reads with --python-use-system-env) aborts at the first
# such call with this message, where the release allocator corrupts its heap.
GIL_ABORT = "Python memory allocator called without holding the GIL"


def debug_alloc_env(tmp):
    """The add-on's test environment with Python's debug allocator, and no
    Python path of ours leaking into Blender's Python."""
    env = R.blender_env(tmp, {"PYTHONMALLOC": "debug", "PYTHONFAULTHANDLER": "1"})
    for k in ("PYTHONPATH", "PYTHONHOME", "PYTHONSTARTUP", "PYTHONUSERBASE"):
        env.pop(k, None)
    return env


@needs_blender
@pytest.mark.parametrize("mode,aborts", [("thread,override", True), ("thread", False),
                                         ("override", False)])
def test_blender_uses_python_without_the_gil_in_an_overridden_operator(tmp_path, mode, aborts):
    """The cause without the engine (tests/blender/addon_gil_probe.py): a
    Python thread holding the GIL while the main thread runs operators inside
    bpy.context.temp_override aborts the debug allocator on the main thread;
    either alone does not.  Fails when a Blender without the bug is used:
    then the tests' rule (no override while an engine's Python may run) can go."""
    p = subprocess.run([R.BLENDER, "-b", "--factory-startup", "--python-use-system-env",
                        "--python", os.path.join(R.BLENDER_DIR, "addon_gil_probe.py"), "--", mode],
                       env=debug_alloc_env(tmp_path), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=300, cwd=str(tmp_path))
    out = p.stdout
    assert "PROBE_ALLOC pymalloc_debug" in out, out[-3000:]  # the env reached Blender's Python
    if aborts:
        assert GIL_ABORT in out and p.returncode != 0 and "PROBE_DONE" not in out, out[-3000:]
        # the main thread, inside the operator call
        assert "Current thread" in out and "bpy/ops.py" in out.split("Current thread")[1]
    else:
        assert GIL_ABORT not in out and p.returncode == 0 and "PROBE_DONE" in out, out[-3000:]


RACE_SIZE = SIZE     # the resolution
RACE_STEP = 0.2      # the Cloud's SampStep: a 1920x1080 render of 10-60 s here
# material preview beside the render, its tiles written as soon as done, the
# window redrawn by an operator every 0.05 s (tests/blender/addon_race_stress.py)
RACE_OPTIONS = "material,eager,redraw"


@needs_x
@pytest.mark.parametrize("override", [False])
def test_gui_render_with_operators_beside_it_keeps_python_heap_sound(tmp_path, override):
    """A first render of a session at 1920x1080 in a window, the material
    preview rendering beside it and an operator redrawing the window every
    0.05 s, as the GUI tests now call operators (no context override), under
    Python's debug allocator: no Python allocation without the GIL, the
    render finishes and writes its tiles.  With the overrides the tests used
    before (override=True: the render started and the redraws called inside
    bpy.context.temp_override) the same session aborts, the main thread in the
    operator (10 of 10 sessions here; docs/design.md).  That case is a race,
    likely but not certain in one session, so the suite runs override=False
    only; test_blender_uses_python_without_the_gil_in_an_overridden_operator
    shows the cause deterministically (a thread holding the GIL throughout)."""
    blend = tmp_path / "empty.blend"
    R.run(["-b", "--factory-startup", "--python-expr",
           f"import bpy; bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})"], tmp_path)
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", R.BLENDER, "--factory-startup",
           "--python-use-system-env", "--addons", "bi_clouds", str(blend), "--python",
           os.path.join(R.BLENDER_DIR, "addon_race_stress.py"), "--", str(RACE_SIZE[0]),
           str(RACE_SIZE[1]), str(RACE_STEP), RACE_OPTIONS + (",override" if override else "")]
    p = subprocess.run(cmd, env=debug_alloc_env(tmp_path), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=600, cwd=str(tmp_path))
    out = p.stdout
    assert "RACE_ALLOC pymalloc_debug" in out, out[-3000:]
    if override:
        assert GIL_ABORT in out, out[-3000:]
        assert "bpy/ops.py" in out.split("Current thread")[1], out[-3000:]
        return
    assert GIL_ABORT not in out and "Fatal Python error" not in out, out[-3000:]
    assert "Traceback" not in out and "BI_CLOUDS error" not in out, out[-3000:]
    assert f"BI_CLOUDS: rendered {RACE_SIZE[0]}x{RACE_SIZE[1]} " in out, out[-3000:]
    assert R.lines(out, "RACE_DONE "), out[-3000:]
    writes = int(R.lines(out, "RACE_WRITES ")[0].split()[1])
    redraws = int(R.lines(out, "RACE_REDRAWS ")[0].split()[1])
    print(f"tile writes {writes}, redraws by an operator {redraws}")
    assert writes > 0 and redraws > 0, (writes, redraws)
