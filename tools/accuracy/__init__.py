# SPDX-License-Identifier: GPL-2.0-or-later
"""What accuracy costs in time: sweep a scene's quality settings one axis at a
time and measure render time against the error from a converged render.

Modules: axes (the table of swept settings and the reference settings),
metrics (RMSE, max error, PSNR, Pareto front, convergence order), engine
(in-process renders through the add-on's ctypes binding, .blend export),
report (CSV, Markdown, plot, contact sheet), sweep (the command line)."""
