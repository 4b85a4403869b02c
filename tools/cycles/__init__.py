# SPDX-License-Identifier: GPL-2.0-or-later
"""tools/bench_cycles: BI Clouds against Cycles (see bench.py)."""
