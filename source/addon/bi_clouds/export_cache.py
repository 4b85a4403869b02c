# SPDX-License-Identifier: GPL-2.0-or-later
"""What a viewport session keeps of Blender's data between two exports.

The viewport re-exports the scene after every change the depsgraph reports.
Settings, materials and matrices are a few field copies; what costs time is
reading geometry (vertices and triangles through foreach_get).  DataCache
keeps those arrays, keyed as the exporter keys meshes, with the names of the
datablocks they were read from.  Before each export,
`forget_updated(depsgraph)` drops every entry the depsgraph's updates touch:
an object or its data updated in geometry (edits, modifiers, a frame change
that re-evaluates them).  So an export after a change re-reads only the
geometry the change touched; the rest is copied from the arrays read before
(`reads` and `reuses` count both, for tests).  Image pixels are read at
every export: writing pixels from Python (Image.pixels, Image.update) sends
the depsgraph no update, so a cache of them could not know it is stale.

A DataCache belongs to one thread (the main thread: exports read bpy)."""


class DataCache:
    def __init__(self):
        self.meshes = {}  # exporter's mesh key -> (arrays, names it depends on)
        self.reads = 0    # arrays read from Blender through this cache
        self.reuses = 0   # arrays copied from it instead

    def forget_updated(self, depsgraph):
        """Drop the entries that `depsgraph.updates` (a view_update's or a
        depsgraph_update_post handler's) say are stale."""
        changed = {u.id.name for u in depsgraph.updates if u.is_updated_geometry}
        if changed:
            self.meshes = {k: v for k, v in self.meshes.items() if not (v[1] & changed)}

    def mesh(self, key):
        """The arrays kept for mesh key `key`, or None."""
        hit = self.meshes.get(key)
        if hit is None:
            return None
        self.reuses += 1
        return hit[0]

    def keep_mesh(self, key, ob, arrays):
        """Keep `arrays` read from evaluated object `ob` under `key`: stale
        when the object or its data changes geometry."""
        names = {ob.name, ob.original.name}
        data = getattr(ob, "data", None)
        if data is not None:
            names.update({data.name, getattr(data.original, "name", data.name)})
        self.meshes[key] = (arrays, names)
        self.reads += 1

    def retain(self, keys):
        """Drop the entries of meshes an export no longer used (deleted or
        hidden objects), so the cache holds one scene's geometry at most."""
        keys = set(keys)
        self.meshes = {k: v for k, v in self.meshes.items() if k in keys}
