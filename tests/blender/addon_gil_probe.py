# SPDX-License-Identifier: GPL-2.0-or-later
"""Issue 17 item 6's root cause, without the engine: does Blender's main
thread use Python's allocator without holding the GIL while an operator
called from Python runs, and another Python thread holds the GIL?

Blender releases the GIL while an operator called from Python runs (so that
the threads it starts can take it).  Inside a context override
(bpy.context.temp_override or a context dict) the operator's C code reads
and edits the override's Python dict; Blender 3.4.1 takes the GIL for that
only if PyC_IsInterpreterActive() is false, and that asks whether *a* thread
holds the GIL (PyThreadState_GetDict() of Python 3.11's current thread
state, which belongs to whichever thread holds the GIL), not whether this
one does.  So when another thread's Python holds it (a render's export or
tile writes, a material preview, the viewport's thread), the main thread
goes on without the GIL and allocates and frees Python objects at the same
time as that thread: Python's heap is corrupted.  Run with PYTHONMALLOC=debug
(and --python-use-system-env) the allocator aborts at the first such call,
"Python memory allocator called without holding the GIL".

Arguments: MODE, a comma separated subset of
  thread    a Python thread holds the GIL as much as it can meanwhile (2 ms
            C calls that keep it, as PyDLL does; the engine's Python does the
            same between its bytecodes)
  override  the operators run inside bpy.context.temp_override(scene=...)
Prints PROBE_ALLOC <allocator>, then PROBE_DONE after OPERATOR_CALLS calls
(never reached when the allocator aborted).
"""
import ctypes
import sys
import threading
import time

import bpy

MODE = set(sys.argv[sys.argv.index("--") + 1].split(","))  # no add-on needed
# operator calls made: each has a few context lookups after a few ms of work
# (the sphere's mesh), ample for the GIL to change hands to the thread
OPERATOR_CALLS = 40
HOLD_MICROSECONDS = 2000  # one C call of the thread, the GIL kept


def hold_gil(stop):
    keep = ctypes.PyDLL(None)  # PyDLL: foreign calls keep the GIL
    while not stop.is_set():
        keep.usleep(HOLD_MICROSECONDS)


try:
    import _testcapi
    print(f"PROBE_ALLOC {_testcapi.pymem_getallocatorsname()}", flush=True)
except ImportError as e:
    print(f"PROBE_ALLOC unknown ({e})", flush=True)
stop = threading.Event()
if "thread" in MODE:
    threading.Thread(target=hold_gil, args=(stop,), daemon=True).start()
    time.sleep(0.05)
for _ in range(OPERATOR_CALLS):
    if "override" in MODE:
        with bpy.context.temp_override(scene=bpy.context.scene):
            bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32)
    else:
        bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32)
stop.set()
print(f"PROBE_DONE {len(bpy.data.objects)} objects", flush=True)
