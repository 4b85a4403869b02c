# SPDX-License-Identifier: GPL-2.0-or-later
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import pytest  # noqa: E402

import relib  # noqa: E402


def pytest_sessionstart(session):
    if not os.path.exists(relib.BICLOUDS):
        raise pytest.UsageError(f"{relib.BICLOUDS} is missing: build with `tools/build` first")
