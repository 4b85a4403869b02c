# SPDX-License-Identifier: GPL-2.0-or-later
"""pytest side of the add-on tests: run Blender with the add-on linked into a
temporary user scripts folder (BLENDER_USER_SCRIPTS) and a temporary config
folder (BLENDER_USER_CONFIG), so the user's own Blender setup is never read
or changed."""

import os
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ADDON = os.path.join(REPO, "source", "addon", "bi_clouds")
BLENDER_DIR = os.path.join(REPO, "tests", "blender")
LIB = os.path.join(REPO, "build", "release", "lib", "libbiclouds.so")
BLENDER = os.environ.get("BLENDER", "blender")
ENGINE_LINE = "BI_CLOUDS: rendered "


def blender_env(tmp, extra=None):
    """Environment with the add-on linked as <tmp>/scripts/addons/bi_clouds."""
    tmp = str(tmp)
    addons = os.path.join(tmp, "scripts", "addons")
    os.makedirs(addons, exist_ok=True)
    link = os.path.join(addons, "bi_clouds")
    if not os.path.islink(link):
        os.symlink(ADDON, link)
    os.makedirs(os.path.join(tmp, "config"), exist_ok=True)
    env = dict(os.environ)
    env.pop("BI_CLOUDS_LIB", None)
    env["BLENDER_USER_SCRIPTS"] = os.path.join(tmp, "scripts")
    env["BLENDER_USER_CONFIG"] = os.path.join(tmp, "config")
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    if extra:
        env.update(extra)
    return env


STATS_LINE = "BI_CLOUDS stats: "
NONFINITE = "nonfinite_replaced "


def stats_nonfinite(out):
    """The non-finite counters (RE_Stats.nonfinite_replaced) of every
    render's stats line in Blender's output."""
    counts = []
    for line in lines(out, STATS_LINE):
        assert NONFINITE in line, f"stats line without the non-finite counter: {line[:300]}"
        counts.append(int(line.split(NONFINITE)[1].split(",")[0]))
    return counts


def run(args, tmp, env_extra=None, timeout=300, check=True, allow_nonfinite=False):
    """Run blender with `args`; returns (returncode, combined output).  Every
    render's stats line must count 0 non-finite values replaced (issue 22:
    the guard never hides a bug from the tests)."""
    p = subprocess.run([BLENDER] + list(args), env=blender_env(tmp, env_extra),
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout, cwd=str(tmp))
    if check and p.returncode != 0:
        sys.stdout.write(p.stdout[-6000:])
        raise AssertionError(f"blender exited with {p.returncode}")
    if not allow_nonfinite:
        bad = [n for n in stats_nonfinite(p.stdout) if n != 0]
        assert not bad, f"renders replaced non-finite pass values: {bad}"
    return p.returncode, p.stdout


def script(name, tmp, *script_args, blend=None, env_extra=None, timeout=300, check=True):
    """Run tests/blender/<name> inside `blender -b --factory-startup --addons bi_clouds`."""
    args = ["-b"] + ([blend] if blend else []) + [
        "--factory-startup", "--addons", "bi_clouds", "--python-exit-code", "1",
        "--python", os.path.join(BLENDER_DIR, name), "--"] + [str(a) for a in script_args]
    return run(args, tmp, env_extra, timeout, check)


def lines(out, prefix):
    return [l for l in out.splitlines() if l.startswith(prefix)]
