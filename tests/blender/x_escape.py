# SPDX-License-Identifier: GPL-2.0-or-later
"""Press and release Esc on the X display $DISPLAY after DELAY seconds, as a
user would (XTest: the key goes through the X server to Blender's GHOST,
which sets Blender's break flag; Window.event_simulate does not, so it cannot
stop a render job).  Runs as its own process, so a busy Blender cannot delay
the key.  Prints "X_ESCAPE <perf_counter>" (CLOCK_MONOTONIC, the same clock
as Blender's time.perf_counter) when the key was sent.

Usage: python3 x_escape.py DELAY [X Y]   (X, Y: where to put the pointer first)
"""
import ctypes
import ctypes.util
import sys
import time

XK_ESCAPE = 0xFF1B  # X11/keysymdef.h


def main():
    delay = float(sys.argv[1])
    x, y = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) > 3 else (640, 400)
    x11 = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    xtst = ctypes.CDLL(ctypes.util.find_library("Xtst") or "libXtst.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
    x11.XKeysymToKeycode.restype = ctypes.c_ubyte
    x11.XFlush.argtypes = [ctypes.c_void_p]
    x11.XSync.argtypes = [ctypes.c_void_p, ctypes.c_int]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int,
                                       ctypes.c_ulong]
    xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int,
                                          ctypes.c_int, ctypes.c_ulong]
    dpy = x11.XOpenDisplay(None)
    if not dpy:
        print("X_ESCAPE_ERROR cannot open the display", flush=True)
        return 1
    # keys go to the window under the pointer (no window manager under Xvfb)
    xtst.XTestFakeMotionEvent(dpy, -1, x, y, 0)
    x11.XSync(dpy, 0)
    time.sleep(delay)
    kc = x11.XKeysymToKeycode(dpy, XK_ESCAPE)
    xtst.XTestFakeKeyEvent(dpy, kc, 1, 0)
    xtst.XTestFakeKeyEvent(dpy, kc, 0, 0)
    x11.XSync(dpy, 0)
    print(f"X_ESCAPE {time.perf_counter():.4f}", flush=True)
    x11.XCloseDisplay(dpy)
    return 0


if __name__ == "__main__":
    sys.exit(main())
