# SPDX-License-Identifier: GPL-2.0-or-later
"""BI Clouds: Blender Internal with the Cloud material, as a render engine.

Modules: properties (settings where Blender has none), ui (panels),
operators (texture slots, scene export), engine (RenderEngine), export
(depsgraph to the C API), capi (ctypes binding of libbiclouds.so, loaded
once).  Install: tools/install_addon (see docs/addon.md)."""

bl_info = {
    "name": "BI Clouds",
    "author": "BI Clouds authors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Render > Render Engine > Blender Internal Clouds",
    "description": "Blender Internal renderer rebuilt, with the Cloud material "
                   "(participating media from procedural textures)",
    "category": "Render",
    "license": "GPL-2.0-or-later",
}

if "bpy" in locals():
    import importlib
    for _m in (capi, properties, export_volume, export, export_cache, preview, engine, ui,
               operators):  # noqa: F821
        importlib.reload(_m)
else:
    from . import capi, properties, export_volume, export, export_cache, preview, engine, ui, operators  # noqa: F401,E501


_MODULES = (properties, engine, ui, operators)


def register():
    for m in _MODULES:
        m.register()


def unregister():
    for m in reversed(_MODULES):
        m.unregister()
