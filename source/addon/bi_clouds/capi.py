# SPDX-License-Identifier: GPL-2.0-or-later
"""ctypes binding of the BI Clouds render library (libbiclouds.so).

The library is loaded once per Blender session (the first call of `lib()`),
from, in order:
  1. the file named by the environment variable BI_CLOUDS_LIB;
  2. <repo>/build/release/lib/libbiclouds.so, where <repo> is found from the
     add-on's real path (the add-on folder is a symlink into the repository:
     <repo>/source/addon/bi_clouds).
A missing library, a missing symbol or a version other than EXPECTED_VERSION
raise LibraryError with a message saying how to build it; nothing here may
crash Blender.
"""

import ctypes
import os
from ctypes import (POINTER, Structure, c_char_p, c_double, c_float, c_int, c_uint64,
                    c_void_p, CFUNCTYPE)

EXPECTED_VERSION = "0.1.0"
LIB_ENV = "BI_CLOUDS_LIB"
LIB_NAME = "libbiclouds.so"

# RE_DataType (RE_types.h)
SETTINGS, CAMERA, WORLD, TEXTURE, MATERIAL, MTEX, MESH, OBJECT, LAMP, IMAGE, VOXEL = range(11)
DATA_TYPES = 11
MAX_MTEX = 18
MAX_NAME = 64
MAX_OBJECT_MATERIALS = 32

# RE_StatusCode
OK, ERROR_ARGUMENT, ERROR_SCENE, ERROR_IO, ERROR_NOMEM, ERROR_CANCELLED, ERROR_INTERNAL = range(7)

# RE_ImageFormat
IMAGE_EXR_FLOAT, IMAGE_EXR_HALF, IMAGE_PNG8, IMAGE_PNG16 = range(4)


class LibraryError(RuntimeError):
    """The C library cannot be used (missing, incomplete or stale)."""


TileDoneFn = CFUNCTYPE(None, c_void_p, c_int, c_int, c_int, c_int)
ProgressFn = CFUNCTYPE(None, c_void_p, c_float)
CancelFn = CFUNCTYPE(c_int, c_void_p)


class Callbacks(Structure):
    _fields_ = [("tile_done", TileDoneFn), ("progress", ProgressFn), ("cancel", CancelFn),
                ("user", c_void_p)]


class RenderOptions(Structure):
    """RE_RenderOptions (RE_render.h): a light cache store and callbacks
    whose cancel stops the light cache build; zeroed is the default."""
    _fields_ = [("store", c_void_p), ("callbacks", POINTER(Callbacks))]


# RE_Stats begins with these; the uint64 counters after them are named by
# the library (RE_stats_count / RE_stats_name), in the struct's order.
STATS_HEAD = [("time_prepare", c_double), ("time_render", c_double), ("threads", c_int),
              ("tiles", c_int)]


def stats_type(L):
    """The ctypes mirror of RE_Stats, its counter fields read from the
    library L (built once per library)."""
    if L._stats_type is None:
        names = [_s(L.RE_stats_name(i)) for i in range(L.RE_stats_count())]

        class Stats(Structure):
            _fields_ = STATS_HEAD + [(n, c_uint64) for n in names]

            def as_dict(self):
                return {name: getattr(self, name) for name, _ in self._fields_}

        L._stats_type = Stats
    return L._stats_type


def __getattr__(name):
    # capi.Stats: the mirror of the loaded library's RE_Stats
    if name == "Stats":
        return stats_type(lib())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


_P = c_void_p  # opaque RE_Scene* / RE_Render*
_FP = POINTER(c_float)
_IP = POINTER(c_int)

# name: (restype, argtypes).  Grouped so that a library built before the
# render part landed can still export scenes (tests, the export operator).
SCENE_SYMBOLS = {
    "RE_scene_new": (_P, []),
    "RE_scene_free": (None, [_P]),
    "RE_scene_add": (c_int, [_P, c_int, c_char_p]),
    "RE_scene_find": (c_int, [_P, c_int, c_char_p]),
    "RE_scene_count": (c_int, [_P, c_int]),
    "RE_scene_name": (c_char_p, [_P, c_int, c_int]),
    "RE_scene_set_float": (c_int, [_P, c_int, c_int, c_char_p, c_double]),
    "RE_scene_set_string": (c_int, [_P, c_int, c_int, c_char_p, c_char_p]),
    "RE_scene_set_floatv": (c_int, [_P, c_int, c_int, c_char_p, _FP, c_int]),
    "RE_scene_get_float": (c_int, [_P, c_int, c_int, c_char_p, POINTER(c_double)]),
    "RE_scene_get_string": (c_char_p, [_P, c_int, c_int, c_char_p]),
    "RE_scene_get_floatv": (c_int, [_P, c_int, c_int, c_char_p, _FP, c_int]),
    "RE_scene_set_mesh": (c_int, [_P, c_int, c_int, c_void_p, c_int, c_void_p, c_void_p]),
    "RE_scene_get_mesh": (c_int, [_P, c_int, _IP, POINTER(_FP), _IP, POINTER(_IP),
                                  POINTER(_IP)]),
    "RE_scene_set_image": (c_int, [_P, c_int, c_int, c_int, c_int, c_void_p, c_int]),
    "RE_scene_get_image": (c_int, [_P, c_int, _IP, _IP, POINTER(_FP)]),
    "RE_scene_set_object_materials": (c_int, [_P, c_int, c_int, POINTER(c_char_p)]),
    "RE_scene_get_object_material_count": (c_int, [_P, c_int]),
    "RE_scene_get_object_material": (c_char_p, [_P, c_int, c_int]),
    "RE_scene_validate": (c_int, [_P]),
    "RE_scene_error": (c_char_p, [_P]),
    "RE_scene_warning_count": (c_int, [_P]),
    "RE_scene_warning": (c_char_p, [_P, c_int]),
    "RE_scene_field_count": (c_int, [c_int]),
    "RE_scene_field_name": (c_char_p, [c_int, c_int]),
    "RE_scene_field_kind": (c_char_p, [c_int, c_int]),
    "RE_scene_field_doc": (c_char_p, [c_int, c_int]),
    "RE_data_type_name": (c_char_p, [c_int]),
}
RENDER_SYMBOLS = {
    "RE_version": (c_char_p, []),
    "RE_render_new": (_P, [_P, POINTER(RenderOptions)]),
    "RE_render_free": (None, [_P]),
    "RE_render_frame": (c_int, [_P, POINTER(Callbacks)]),
    "RE_render_width": (c_int, [_P]),
    "RE_render_height": (c_int, [_P]),
    "RE_render_pass_count": (c_int, [_P]),
    "RE_render_pass_name": (c_char_p, [_P, c_int]),
    "RE_render_pass_channels": (c_char_p, [_P, c_int]),
    "RE_render_pass": (_FP, [_P, c_char_p, _IP]),
    "RE_render_stats": (None, [_P, c_void_p]),  # RE_Stats *: byref(stats_type(L)())
    "RE_stats_count": (c_int, []),
    "RE_stats_name": (c_char_p, [c_int]),
    "RE_stats_doc": (c_char_p, [c_int]),
    "RE_render_error": (c_char_p, [_P]),
    "RE_render_world_to_camera_view": (None, [_P, _FP, _FP]),
    "RE_render_camera_ray": (None, [_P, c_float, c_float, _FP, _FP]),
}
FILE_SYMBOLS = {
    "RE_scenefile_write": (c_int, [_P, c_char_p, c_char_p, c_int]),
    "RE_scenefile_read": (c_int, [c_char_p, POINTER(_P), c_char_p, c_int]),
}
# Light cache kept across the frames of an animation (optional: a library
# without it renders every frame with its own cache).
STORE_SYMBOLS = {
    "RE_light_cache_store_new": (_P, []),
    "RE_light_cache_store_free": (None, [_P]),
}
# Texture evaluation (RE_texture.h): tests and tools.
TEXTURE_SYMBOLS = {
    "RE_texture_evaluate": (c_int, [_P, c_int, _FP, _FP]),
}
# Voxel grids (RE_scene.h, issue 19): smoke domains' grids, Volume objects' files.
VOXEL_SYMBOLS = {
    "RE_scene_set_voxels": (c_int, [_P, c_int, c_int, c_int, c_int, c_int, c_void_p]),
    "RE_scene_voxel_box": (c_int, [_P, c_int, _FP]),
    "RE_scene_voxel_info": (c_int, [_P, c_int, _IP, _IP, POINTER(c_double)]),
}
# Field defaults, ranges and enum items (properties.py builds its properties from them).
FIELD_SYMBOLS = {
    "RE_scene_field_index": (c_int, [c_int, c_char_p]),
    "RE_scene_field_range": (c_int, [c_int, c_int, POINTER(c_double), POINTER(c_double),
                                     POINTER(c_double)]),
    "RE_scene_field_item_count": (c_int, [c_int, c_int]),
    "RE_scene_field_item": (c_char_p, [c_int, c_int, c_int]),
}
# RE_render_new's message when its options' cancel callback stopped it.
CANCELLED_MESSAGE = "render cancelled"
GROUPS = {"scene": SCENE_SYMBOLS, "render": RENDER_SYMBOLS, "file": FILE_SYMBOLS,
          "store": STORE_SYMBOLS, "texture": TEXTURE_SYMBOLS,
          "fields": FIELD_SYMBOLS, "voxel": VOXEL_SYMBOLS}

_BUILD_HINT = "build it with `scons -Q -j2` in the repository ({repo})"


def repo_dir():
    """The repository holding this add-on (resolving the add-on symlink)."""
    here = os.path.realpath(os.path.dirname(os.path.abspath(__file__)))
    return os.path.dirname(os.path.dirname(os.path.dirname(here)))


def library_path():
    """Where the library is looked for (BI_CLOUDS_LIB wins)."""
    env = os.environ.get(LIB_ENV)
    if env:
        return env
    return os.path.join(repo_dir(), "build", "release", "lib", LIB_NAME)


class _Library:
    """The loaded CDLL with the symbols that could be bound, and which not."""

    def __init__(self, path):
        self.path = path
        self.cdll = ctypes.CDLL(path)
        self.missing = {}
        self._stats_type = None
        for group, table in GROUPS.items():
            for name, (restype, argtypes) in table.items():
                try:
                    fn = getattr(self.cdll, name)
                except AttributeError:
                    self.missing.setdefault(group, []).append(name)
                    continue
                fn.restype = restype
                fn.argtypes = argtypes
                setattr(self, name, fn)
        self.version = None
        if "RE_version" not in self.missing.get("render", []):
            self.version = self.RE_version().decode()


_loaded = None      # _Library once loaded
_load_error = None  # message if loading failed (not retried: load once)


def _load():
    global _loaded, _load_error
    if _loaded is None and _load_error is None:
        path = library_path()
        hint = _BUILD_HINT.format(repo=repo_dir())
        if not os.path.exists(path):
            _load_error = (f"BI Clouds render library not found at {path}: {hint}, "
                           f"or point {LIB_ENV} at libbiclouds.so")
        else:
            try:
                _loaded = _Library(path)
            except OSError as e:
                _load_error = f"BI Clouds render library {path} cannot be loaded ({e}): {hint}"
    if _load_error is not None:
        raise LibraryError(_load_error)
    return _loaded


def lib(groups=("scene", "render")):
    """The library, checked to have every symbol of `groups` ("scene",
    "render", "file") and, when "render" is asked, the expected version.
    Raises LibraryError with a message saying how to fix it."""
    L = _load()
    hint = _BUILD_HINT.format(repo=repo_dir())
    for g in groups:
        if L.missing.get(g):
            raise LibraryError(
                f"BI Clouds render library {L.path} lacks {', '.join(L.missing[g][:4])}"
                f"{' ...' if len(L.missing[g]) > 4 else ''} (stale or incomplete): "
                f"re{hint}")
    if "render" in groups and L.version != EXPECTED_VERSION:
        raise LibraryError(
            f"BI Clouds render library {L.path} is version {L.version}, the add-on expects "
            f"{EXPECTED_VERSION} (stale build): re{hint}")
    return L


def reset():
    """Forget the loaded library (tests only: the CDLL stays mapped)."""
    global _loaded, _load_error
    _loaded = None
    _load_error = None


def _s(b):
    return b.decode() if b is not None else None


def fields(L, dtype):
    """{name: (kind, doc)} of a datablock type, in table order."""
    out = {}
    for i in range(L.RE_scene_field_count(dtype)):
        out[_s(L.RE_scene_field_name(dtype, i))] = (_s(L.RE_scene_field_kind(dtype, i)),
                                                    _s(L.RE_scene_field_doc(dtype, i)))
    return out


def field_info(L, dtype, name):
    """The C table's entry of field `name` of a datablock type: {"kind", "default"
    (a float, or a 3-tuple for vec3/color), "min", "max" (None where the library
    leaves it unbounded, |bound| >= 1e30), "items" (enum identifiers, item k is
    value k)}.  KeyError when the type has no such field."""
    i = L.RE_scene_field_index(dtype, name.encode())
    if i < 0:
        raise KeyError(f"{name}: no such field of data type {dtype}")
    d = (c_double * 3)()
    lo, hi = c_double(), c_double()
    L.RE_scene_field_range(dtype, i, d, ctypes.byref(lo), ctypes.byref(hi))
    kind = _s(L.RE_scene_field_kind(dtype, i))
    items = [_s(L.RE_scene_field_item(dtype, i, k))
             for k in range(L.RE_scene_field_item_count(dtype, i))]
    unbounded = 1e30 * (1 - 1e-12)
    return {"kind": kind, "default": tuple(d) if kind in ("vec3", "color") else d[0],
            "min": None if lo.value <= -unbounded else lo.value,
            "max": None if hi.value >= unbounded else hi.value, "items": items}


class SceneError(RuntimeError):
    """A call on an RE_Scene failed; the message names the datablock and field."""


class Scene:
    """Owning wrapper of an RE_Scene*, with checked setters."""

    def __init__(self, L=None):
        self.L = L or lib(("scene",))
        self.ptr = self.L.RE_scene_new()
        if not self.ptr:
            raise SceneError("out of memory creating a scene")
        self._fields = {}

    def free(self):
        if self.ptr:
            self.L.RE_scene_free(self.ptr)
            self.ptr = None

    def __del__(self):
        try:
            self.free()
        except Exception:
            pass

    def error(self):
        return _s(self.L.RE_scene_error(self.ptr)) or ""

    def warnings(self):
        return [_s(self.L.RE_scene_warning(self.ptr, i))
                for i in range(self.L.RE_scene_warning_count(self.ptr))]

    def fields(self, dtype):
        if dtype not in self._fields:
            self._fields[dtype] = fields(self.L, dtype)
        return self._fields[dtype]

    def _check(self, status, what):
        if status != OK:
            raise SceneError(f"{what}: {self.error()}")

    def add(self, dtype, name):
        i = self.L.RE_scene_add(self.ptr, dtype, name.encode())
        if i < 0:
            raise SceneError(self.error())
        return i

    def find(self, dtype, name):
        return self.L.RE_scene_find(self.ptr, dtype, name.encode())

    def count(self, dtype):
        return self.L.RE_scene_count(self.ptr, dtype)

    def set(self, dtype, i, field, value):
        """Set a field of any kind, choosing the setter from the table."""
        kind = self.fields(dtype).get(field, (None,))[0]
        if kind in ("enum", "ref", "string") or isinstance(value, str):
            st = self.L.RE_scene_set_string(self.ptr, dtype, i, field.encode(),
                                            str(value).encode())
        elif kind in ("vec3", "color", "matrix", "floats") or hasattr(value, "__len__"):
            vals = [float(v) for v in value]
            arr = (c_float * max(1, len(vals)))(*vals)
            st = self.L.RE_scene_set_floatv(self.ptr, dtype, i, field.encode(), arr,
                                            len(vals))
        else:
            st = self.L.RE_scene_set_float(self.ptr, dtype, i, field.encode(),
                                           float(value))
        self._check(st, f"setting {field} = {value!r}")

    def get(self, dtype, i, field, count=None):
        kind = self.fields(dtype).get(field, (None,))[0]
        if kind in ("enum", "ref", "string"):
            return _s(self.L.RE_scene_get_string(self.ptr, dtype, i, field.encode()))
        if kind in ("vec3", "color", "matrix", "floats"):
            n = count or {"vec3": 3, "color": 3, "matrix": 16}.get(kind, 256)
            arr = (c_float * n)()
            self._check(self.L.RE_scene_get_floatv(self.ptr, dtype, i, field.encode(), arr,
                                                   n), f"reading {field}")
            return list(arr)
        v = c_double()
        self._check(self.L.RE_scene_get_float(self.ptr, dtype, i, field.encode(),
                                              ctypes.byref(v)), f"reading {field}")
        return v.value

    def set_mesh(self, mesh_id, co, tris, mat_index):
        """co: float32 (n, 3), tris: int32 (m, 3), mat_index: int32 (m,) or None;
        all C-contiguous numpy arrays."""
        st = self.L.RE_scene_set_mesh(
            self.ptr, mesh_id, int(co.shape[0]), co.ctypes.data, int(tris.shape[0]),
            tris.ctypes.data, mat_index.ctypes.data if mat_index is not None else None)
        self._check(st, "setting the mesh geometry")

    def get_mesh(self, mesh_id):
        """(co list of xyz, tris list of 3, mat_index list) as stored."""
        nv, nt = c_int(), c_int()
        co, tris, mi = _FP(), _IP(), _IP()
        self._check(self.L.RE_scene_get_mesh(self.ptr, mesh_id, ctypes.byref(nv),
                                             ctypes.byref(co), ctypes.byref(nt),
                                             ctypes.byref(tris), ctypes.byref(mi)),
                    "reading the mesh")
        return nv.value, co, nt.value, tris, mi

    def set_image(self, image_id, pixels, premultiplied):
        """pixels: float32 numpy array (height, width, channels), C-contiguous,
        rows bottom to top; the library copies it."""
        h, w, ch = pixels.shape
        st = self.L.RE_scene_set_image(self.ptr, image_id, int(w), int(h), int(ch),
                                       pixels.ctypes.data, 1 if premultiplied else 0)
        self._check(st, "setting the image's pixels")

    def set_voxels(self, voxel_id, values):
        """RE_scene_set_voxels: values a float32 numpy array (nz, ny, nx) or
        (nz, ny, nx, channels), C-contiguous (x fastest, as Blender's
        FluidDomainSettings grids); the library copies it."""
        L = lib(("scene", "voxel"))
        v = values if values.ndim == 4 else values[..., None]
        nz, ny, nx, ch = v.shape
        st = L.RE_scene_set_voxels(self.ptr, voxel_id, int(nx), int(ny), int(nz), int(ch),
                                   v.ctypes.data)
        self._check(st, "setting the voxel grid")

    def voxel_box(self, voxel_id):
        """RE_scene_voxel_box: the row-major 4x4 (16 floats) mapping the
        texture box [-1, 1]^3 onto the grid's object-space extent (loads the grid)."""
        L = lib(("scene", "voxel"))
        m = (c_float * 16)()
        self._check(L.RE_scene_voxel_box(self.ptr, voxel_id, m), "loading the voxel grid")
        return list(m)

    def voxel_info(self, voxel_id):
        """RE_scene_voxel_info: ((nx, ny, nz), channels, bytes of the sparse store)."""
        L = lib(("scene", "voxel"))
        res, ch, nbytes = (c_int * 3)(), c_int(), c_double()
        self._check(L.RE_scene_voxel_info(self.ptr, voxel_id, res, ctypes.byref(ch),
                                          ctypes.byref(nbytes)), "reading the voxel grid")
        return tuple(res), ch.value, nbytes.value

    def evaluate_texture(self, tex_id, co):
        """RE_texture_evaluate: (r, g, b, intensity) at texture coordinates co."""
        L = lib(("scene", "texture"))
        c = (c_float * 3)(*[float(v) for v in co])
        out = (c_float * 4)()
        self._check(L.RE_texture_evaluate(self.ptr, tex_id, c, out), "evaluating a texture")
        return list(out)

    def set_object_materials(self, ob_id, names):
        arr = (c_char_p * max(1, len(names)))(*[n.encode() for n in names])
        self._check(self.L.RE_scene_set_object_materials(self.ptr, ob_id, len(names), arr),
                    "setting the object's materials")

    def object_materials(self, ob_id):
        n = self.L.RE_scene_get_object_material_count(self.ptr, ob_id)
        return [_s(self.L.RE_scene_get_object_material(self.ptr, ob_id, k)) for k in range(n)]

    def validate(self):
        self._check(self.L.RE_scene_validate(self.ptr), "validating the scene")

    def write(self, path):
        L = lib(("scene", "file"))
        buf = ctypes.create_string_buffer(1024)
        st = L.RE_scenefile_write(self.ptr, path.encode(), buf, len(buf))
        if st != OK:
            raise SceneError(f"writing {path}: {buf.value.decode(errors='replace')}")
