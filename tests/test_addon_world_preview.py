# SPDX-License-Identifier: GPL-2.0-or-later
"""The World tab's preview (issue 21) rendered by BI Clouds, in a real
Blender window under Xvfb: the add-on's own panel
(ui.WORLD_PT_bi_clouds_preview: template_preview of the world) makes Blender
render its preview scene with the world through the engine's render() with
is_preview; the engine logs each preview render (engine.preview_log and its
"BI_CLOUDS: preview rendered" line).  tests/blender/addon_world_preview.py
is the Blender side.  BI_CLOUDS_UPDATE_DOCS=1 refreshes
docs/world_preview_*.png."""
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "blender"))
import addon_runner as R  # noqa: E402
from test_addon_viewport import DOC_WIDTH, PREVIEW_LINE, gui, needs_x  # noqa: E402

# The World tab's preview is a strip: Blender sizes it to the panel, several
# times wider than high (the material ball's is square).
MIN_STRIP_ASPECT = 2.0
# A Paper sky from red (horizon) to blue (zenith) over the preview's rows:
# the blue share b / (r + b) of the screenshot's mixed pixels falls by at
# least this much from the top row of the preview to its bottom row (about
# 0.6 in the sRGB coded screenshot; 0 for any sky that is not BI's Paper).
MIN_PAPER_FALL = 0.3
MIN_PREVIEW_ROWS = 64  # the strip's height at the factory layout's scale


def strips(out, phase):
    line = R.lines(out, f"WP_RENDERS {phase}")
    assert line, out[-3000:]
    return [tuple(int(v) for v in s.split("x")) for s in line[0].split()[2:]]


@needs_x
def test_world_preview_rendered_by_bi_clouds(tmp_path):
    """The World tab on demo_smoke renders its preview with BI Clouds, and
    again when the world changes; the second, a Paper sky from red to blue,
    is in the window as BI's Paper sky draws it: blue at the top, red at the
    bottom, mixed in between."""
    demo, paper = tmp_path / "world_demo.png", tmp_path / "world_paper.png"
    out = gui(tmp_path, os.path.join(R.REPO, "demos", "demo_smoke.blend"),
              "addon_world_preview.py", demo, paper)
    assert "WP_DONE" in out, out[-3000:]
    for phase, shot in (("demo", demo), ("paper", paper)):
        renders = strips(out, phase)
        assert renders, f"no preview rendered by BI Clouds ({phase}):\n{out[-3000:]}"
        w, h = renders[-1]
        assert w >= MIN_STRIP_ASPECT * h, (phase, renders)
        assert f"{PREVIEW_LINE}{w}x{h} " in out, out[-3000:]
        assert f"WP_SHOT {shot} True" in out, out[-3000:]
    pixels, rows, slope = R.lines(out, "WP_PAPER ")[0].split()[1:]
    rows, slope = int(rows), float(slope)
    print(f"\nWorld preview: {strips(out, 'paper')[-1]}, Paper sky over {rows} rows "
          f"({pixels} pixels), blue share falls {-slope * rows:.2f} top to bottom")
    assert rows >= MIN_PREVIEW_ROWS, out[-2000:]
    assert -slope * rows >= MIN_PAPER_FALL, f"no Paper sky in the World tab's preview: {slope}"
    if os.environ.get("BI_CLOUDS_UPDATE_DOCS"):
        for name, shot in (("demo_smoke", demo), ("paper", paper)):
            subprocess.run(["oiiotool", str(shot), "--resize", f"{2 * DOC_WIDTH}x0", "-o",
                            os.path.join(R.REPO, "docs", f"world_preview_{name}.png")],
                           check=True)
