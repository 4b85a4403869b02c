# SPDX-License-Identifier: GPL-2.0-or-later
"""Export of voxel media (issue 19, docs/addon.md "Smoke simulations and
Volume objects"): the C library's VOXEL datablocks from

- a fluid domain (Mantaflow gas, baked): one datablock per grid used (its
  FluidDomainSettings.<grid>_grid of the current frame, copied with
  RE_scene_set_voxels over the domain's bound box in object space; in a
  scene file written by the export operator, scalar grids as .bvox files
  beside it);
- a Volume object (OpenVDB file on disk): file_format OPENVDB, the grid named
  by its Cloud material's Volume Grid (default "density");
- a Voxel Data texture (the add-on's texture setting): a domain's grid or a
  file of its own.

What cannot be read (a Volume without a file, a domain not baked at the
frame) is a warning naming the object; export.py then leaves it out.
"""

import os
import re
import struct
import tempfile

import bpy
import numpy as np

from . import capi
from .capi import VOXEL

# FluidDomainSettings grid of each Voxel Data domain grid (properties.DOMAIN_GRIDS)
# and its channels (color_grid is RGBA).
DOMAIN_GRID_ATTRS = {"DENSITY": ("density_grid", 1), "FLAME": ("flame_grid", 1),
                     "HEAT": ("heat_grid", 1), "TEMPERATURE": ("temperature_grid", 1),
                     "COLOR": ("color_grid", 4)}
# Mantaflow's data cache files (cache_directory/data/fluid_data_####<ext>).
CACHE_EXTENSIONS = {"OPENVDB": ".vdb", "UNI": ".uni", "RAW": ".raw"}
BVOX_FRAMES = 1  # one frame per .bvox written: the grid of the exported frame


def fluid_domain(ob):
    """The FLUID modifier of a gas (smoke / fire) domain object, or None."""
    for md in getattr(ob, "modifiers", ()):
        if md.type == "FLUID" and md.fluid_type == "DOMAIN" and \
                md.domain_settings.domain_type == "GAS":
            return md
    return None


def domain_cache_file(ob, md, frame):
    """The data cache file Mantaflow reads the domain's grids of `frame` from
    (it need not exist)."""
    ds = md.domain_settings
    cache = bpy.path.abspath(ds.cache_directory, library=ob.original.library)
    ext = CACHE_EXTENSIONS.get(ds.cache_data_format, ".vdb")
    return os.path.join(cache, "data", f"fluid_data_{frame:04d}{ext}")


def sequence_path(path, frame):
    """The file of frame `frame` of the image sequence `path` is one of:
    the last run of digits in its name (before the extension) replaced by the
    frame number, zero-padded to the run's width, as Blender numbers image
    sequences.  A name without digits is the same file for every frame."""
    head, tail = os.path.split(path)
    stem, ext = os.path.splitext(tail)
    m = re.match(r"^(.*?)(\d+)(\D*)$", stem)
    if not m:
        return path
    return os.path.join(head, f"{m.group(1)}{frame:0{len(m.group(2))}d}{m.group(3)}{ext}")


def read_slice(path, what):
    """One slice of an image sequence: (height, width) float32, rows bottom
    to top, each value the mean of the pixel's R, G and B as stored (no
    colour management: voxel data are data)."""
    if not os.path.exists(path):
        raise ValueError(f"{what}: field 'image': slice {path} not found")
    img = bpy.data.images.load(path, check_existing=False)
    try:
        w, h, ch = img.size[0], img.size[1], img.channels
        px = np.empty(w * h * ch, dtype=np.float32)
        img.pixels.foreach_get(px)
    finally:
        bpy.data.images.remove(img)
    px = px.reshape(h, w, ch)
    return px[..., :3].mean(axis=2) if ch >= 3 else px[..., 0]


def write_bvox(path, grid):
    """BI's Blender Voxel file: int32 little-endian nx ny nz frames, then
    float32 voxels x fastest (grid: (nz, ny, nx) float32)."""
    nz, ny, nx = grid.shape
    with open(path, "wb") as f:
        f.write(struct.pack("<4i", nx, ny, nz, BVOX_FRAMES))
        f.write(np.ascontiguousarray(grid, dtype="<f4").tobytes())


class VoxelExport:
    """The VOXEL datablocks of one Exporter (export.py): each grid once.
    `bvox_dir` / `bvox_prefix`: a scene file export writes scalar domain
    grids there as <prefix>_<name>.bvox (paths relative to the scene file)."""

    def __init__(self, ex, bvox_dir=None, bvox_prefix=""):
        self.ex = ex
        self.sc = ex.sc
        self.bvox_dir, self.bvox_prefix = bvox_dir, bvox_prefix
        self.names = {}  # key -> C voxel datablock name
        self.info = {"voxels": 0, "voxel_values": 0}

    def _add(self, key, base):
        from .export import cname
        name = cname(f"{base}")
        k = 1
        while self.sc.find(VOXEL, name) >= 0:
            name = cname(f"{base}#{k}")
            k += 1
        vid = self.sc.add(VOXEL, name)
        self.names[key] = name
        self.info["voxels"] += 1
        return vid, name

    # -- fluid domains ----------------------------------------------------------
    def domain_not_baked(self, ob, what):
        """None when the domain's grids of the current frame are there, else
        the reason (for a warning naming `what`)."""
        md = fluid_domain(ob)
        frame = self.ex.scene.frame_current
        path = domain_cache_file(ob, md, frame)
        if not os.path.exists(path):
            return (f"{what}: fluid domain (modifier \"{md.name}\") is not baked at frame "
                    f"{frame} (no {path}): not rendered")
        ds = md.domain_settings
        if len(ds.density_grid) == 0:
            return f"{what}: fluid domain (modifier \"{md.name}\") holds no grids: not rendered"
        return None

    def domain_grid(self, ob, grid, what):
        """The C name of grid `grid` (DOMAIN_GRID_ATTRS) of the evaluated domain
        object `ob` of the current frame; ExportError-free: the caller checks
        domain_not_baked first.  Raises ValueError for a grid the domain lacks."""
        key = ("domain", ob.original.name, grid)
        if key in self.names:
            return self.names[key]
        ds = fluid_domain(ob).domain_settings
        attr, channels = DOMAIN_GRID_ATTRS[grid]
        nx, ny, nz = (int(v) for v in ds.domain_resolution)
        prop = getattr(ds, attr)
        n = len(prop)
        if n != nx * ny * nz * channels:
            raise ValueError(f"{what}: the domain has no {grid.lower()} grid this frame "
                             f"({n} values for {nx}x{ny}x{nz}; fire needs Flow Type Fire "
                             "or Fire + Smoke)")
        values = np.empty(n, dtype=np.float32)
        prop.foreach_get(values)
        values = values.reshape((nz, ny, nx, channels) if channels > 1 else (nz, ny, nx))
        vid, name = self._add(key, f"{ob.original.name}.{grid.lower()}")
        box = [tuple(v) for v in ob.bound_box]
        self.ex.set(VOXEL, vid, "box_min", [min(c[k] for c in box) for k in range(3)], what)
        self.ex.set(VOXEL, vid, "box_max", [max(c[k] for c in box) for k in range(3)], what)
        if self.bvox_dir is not None and channels == 1:
            fname = f"{self.bvox_prefix}{name}.bvox".replace(os.sep, "_")
            write_bvox(os.path.join(self.bvox_dir, fname), values)
            self.ex.set(VOXEL, vid, "file_format", "BLENDER_VOXEL", what)
            self.ex.set(VOXEL, vid, "filepath", fname, what)
        else:
            try:
                self.sc.set_voxels(vid, values)
            except capi.SceneError as e:
                raise ValueError(f"{what}, {grid.lower()} grid: {e}") from None
        self.info["voxel_values"] += n
        return name

    # -- Volume objects and files -------------------------------------------------
    def volume_file(self, ob, what):
        """(absolute path of the Volume object's OpenVDB file of the current
        frame, None) or (None, the reason it has none)."""
        vol = ob.original.data
        path = getattr(ob.data.grids, "frame_filepath", "") or vol.filepath
        path = bpy.path.abspath(path, library=vol.library)
        if not os.path.exists(path):
            return None, f"{what}: Volume \"{vol.name}\": file {path} not found: not rendered"
        return path, None

    def saved_grids(self, ob, what):
        """The evaluated grids of Volume object `ob` (its modifiers applied,
        e.g. Mesh to Volume, or made in memory) written to an OpenVDB file
        through Blender (VolumeGrids.save): (path, whether it is a temporary
        file the library must load at once, None) or (None, False, the reason)."""
        from .export import cname
        if self.bvox_dir is not None:  # a scene file export: beside the JSON, kept
            fname = f"{self.bvox_prefix}{cname(ob.name)}.vdb".replace(os.sep, "_")
            path, temporary = os.path.join(self.bvox_dir, fname), False
        else:
            fd, path = tempfile.mkstemp(prefix="bi_clouds_", suffix=".vdb")
            os.close(fd)
            temporary = True
        vol = ob.original.data
        if len(ob.data.grids) == 0:
            why = (f"{what}: Volume \"{vol.name}\" has " +
                   ("no file and " if not vol.filepath else "") + "no grids: not rendered")
        elif not ob.data.grids.save(path):
            why = (f"{what}: Volume \"{vol.name}\": Blender could not save its evaluated "
                   f"grids to {path}: not rendered")
        else:
            return path, temporary, None
        if temporary:
            os.unlink(path)
        return None, False, why

    def volume_object(self, ob, what):
        """The C voxel name of a Volume object's grid, or None after a warning.
        Its file when the object shows the file's grids; else (modifiers such
        as Mesh to Volume, grids made in memory) the evaluated grids saved."""
        mat = ob.material_slots[0].material if ob.material_slots else None
        grid = (mat.bi_clouds.volume_grid if mat is not None else "") or "density"
        saved = bool(ob.original.modifiers) or not ob.original.data.filepath
        if saved:
            path, temporary, why = self.saved_grids(ob, what)
        else:
            (path, why), temporary = self.volume_file(ob, what), False
        if path is None:
            self.ex.warn(why)
            return None
        # a scene file names the grids it saved beside itself relative to itself
        fpath = os.path.basename(path) if saved and not temporary else path
        name = self.file_voxels(("volume", ob.original.name, path, grid),
                                f"{ob.original.data.name}.{grid}", what, "OPENVDB", fpath,
                                grid=grid)
        if temporary:
            try:  # the library keeps the loaded grid: the file can go
                self.sc.voxel_box(self.sc.find(VOXEL, name))
            except capi.SceneError as e:
                self.ex.warn(f"{what}: {e}: not rendered")
                name = None
            finally:
                os.unlink(path)
        return name

    def file_voxels(self, key, base, what, file_format, path, grid="", resolution=None,
                    frame=0):
        """A VOXEL datablock reading a file (once per key)."""
        if key in self.names:
            return self.names[key]
        vid, name = self._add(key, base)
        self.ex.set(VOXEL, vid, "file_format", file_format, what)
        self.ex.set(VOXEL, vid, "filepath", path, what)
        if grid:
            self.ex.set(VOXEL, vid, "grid", grid, what)
        if resolution is not None:
            self.ex.set(VOXEL, vid, "resolution", [float(v) for v in resolution], what)
        self.ex.set(VOXEL, vid, "frame", frame, what)
        return name

    def texture_voxels(self, tex, what):
        """The C voxel name of a Voxel Data texture's source.  Raises ValueError
        naming the texture's setting when it has none."""
        v = tex.bi_clouds
        if v.file_format == "IMAGE_SEQUENCE":
            return self.sequence_voxels(tex, what)
        if v.file_format == "NONE":
            dom = v.domain_object
            if dom is None or fluid_domain(dom) is None:
                raise ValueError(f"{what}: field 'domain_object': "
                                 f"{'empty' if dom is None else dom.name + ' is no smoke domain'}")
            dom = dom.evaluated_get(self.ex.depsgraph)
            why = self.domain_not_baked(dom, f'{what}: domain "{dom.name}"')
            if why:
                raise ValueError(why)
            return self.domain_grid(dom, v.domain_grid, what)
        if not v.filepath:
            raise ValueError(f"{what}: field 'filepath' is empty")
        path = bpy.path.abspath(v.filepath, library=tex.library)
        if not os.path.exists(path):
            raise ValueError(f"{what}: field 'filepath': {path} not found")
        # BI: the scene's frame, or the still frame; frame 1 is the file's first
        frame = max(0, (v.still_frame if v.use_still_frame else self.ex.scene.frame_current) - 1)
        return self.file_voxels(("file", path, v.file_format, v.grid, tuple(v.resolution),
                                 frame), f"{tex.name}.voxels", what, v.file_format, path,
                                grid=v.grid if v.file_format == "OPENVDB" else "",
                                resolution=v.resolution, frame=frame)

    def sequence_voxels(self, tex, what):
        """BI's Image Sequence: `slices` images of the sequence from frame
        `slice_start` stacked along z (slice k at voxel z k), read through
        Blender (any format it reads) and given to the library."""
        v = tex.bi_clouds
        if v.image is None:
            raise ValueError(f"{what}: field 'image' is empty")
        base = bpy.path.abspath(v.image.filepath, library=v.image.library)
        key = ("sequence", base, v.slice_start, v.slices)
        if key in self.names:
            return self.names[key]
        slices = [read_slice(sequence_path(base, v.slice_start + k), what)
                  for k in range(v.slices)]
        if any(sl.shape != slices[0].shape for sl in slices):
            raise ValueError(f"{what}: field 'image': the slices differ in size "
                             f"({sorted({sl.shape[::-1] for sl in slices})})")
        vid, name = self._add(key, f"{tex.name}.slices")
        self.ex.set(VOXEL, vid, "file_format", "IMAGE_SEQUENCE", what)
        try:
            self.sc.set_voxels(vid, np.ascontiguousarray(np.stack(slices), dtype=np.float32))
        except capi.SceneError as e:
            raise ValueError(f"{what}, field 'image': {e}") from None
        self.info["voxel_values"] += sum(sl.size for sl in slices)
        return name
