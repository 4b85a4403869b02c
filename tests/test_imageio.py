# SPDX-License-Identifier: GPL-2.0-or-later
"""Image files read back as written (issue 22, item 1).

RE_image_write's EXR is read by a second reader, OpenImageIO's `oiiotool`
(OpenEXR's C++ library), which re-writes it uncompressed; that uncompressed
file is parsed here byte by byte (the layout of OpenEXR's file-layout
document: header attributes, offset table, per scanline its y, size and each
channel's values in name order) and every channel of every pixel compared
bit for bit with what the passes held.  The images are random, tiny ones
(1 x 1: 48 bytes a chunk, where a ZIP stream as long as the data is
common) and incompressible ones (random bits) among them."""

import ctypes
import os
import struct
import subprocess

import numpy as np
import pytest

import relib

EXR_MAGIC = 20000630
PIXEL_BYTES = {0: 4, 1: 2, 2: 4}  # UINT, HALF, FLOAT (OpenEXR PixelType)
PIXEL_DTYPE = {0: np.uint32, 1: np.uint16, 2: np.uint32}  # compared as bits


def read_uncompressed_exr(path):
    """{channel: (pixel type, array of the values' bits, top row first)} of a
    single-part scanline EXR without compression."""
    b = open(path, "rb").read()
    assert struct.unpack_from("<I", b, 0)[0] == EXR_MAGIC
    pos, chans, dw, comp = 8, [], None, None
    while b[pos] != 0:
        fields = []
        for _ in range(2):  # attribute name, type name
            e = b.index(b"\0", pos)
            fields.append(b[pos:e].decode())
            pos = e + 1
        size = struct.unpack_from("<i", b, pos)[0]
        val = b[pos + 4:pos + 4 + size]
        pos += 4 + size
        if fields[0] == "channels":
            q = 0
            while val[q] != 0:
                e = val.index(b"\0", q)
                chans.append((val[q:e].decode(), struct.unpack_from("<i", val, e + 1)[0]))
                q = e + 1 + 16  # pixel type, pLinear + reserved, xSampling, ySampling
        elif fields[0] == "dataWindow":
            dw = struct.unpack_from("<4i", val)
        elif fields[0] == "compression":
            comp = val[0]
    pos += 1
    assert comp == 0, f"{path}: compression {comp}, expected none"
    w, h = dw[2] - dw[0] + 1, dw[3] - dw[1] + 1
    offsets = struct.unpack_from(f"<{h}Q", b, pos)
    data = {name: bytearray() for name, _ in chans}
    for y in range(h):
        o = offsets[y]
        line_y, _size = struct.unpack_from("<ii", b, o)
        assert line_y == dw[1] + y
        o += 8
        for name, ptype in chans:
            n = PIXEL_BYTES[ptype] * w
            data[name] += b[o:o + n]
            o += n
    return {name: (ptype, np.frombuffer(bytes(data[name]), PIXEL_DTYPE[ptype]).reshape(h, w))
            for name, ptype in chans}


def exr_channel_names():
    """(pass, channel index, EXR channel name) as RE_image_write names them."""
    out = [("Combined", i, c) for i, c in enumerate("RGBA")] + [("Depth", 0, "Z")]
    out += [("Cloud", i, "Cloud." + c) for i, c in enumerate("RGBA")]
    out += [("Shadow", i, "Shadow." + c) for i, c in enumerate("RGB")]
    return out


class Writer:
    """An empty scene's render of w x h whose passes are overwritten with
    given values and written with RE_image_write."""

    def __init__(self, w, h):
        c = relib.capi()
        self.L = L = c.lib(("scene", "render", "file"))
        path = relib.write_json(relib.base_scene(w, h))
        self.sp = ctypes.c_void_p()
        err = ctypes.create_string_buffer(2048)
        try:
            assert L.RE_scenefile_read(path.encode(), ctypes.byref(self.sp), err, len(err)) == 0
        finally:
            os.unlink(path)
        self.r = L.RE_render_new(self.sp, None)
        assert self.r
        assert L.RE_render_frame(self.r, ctypes.byref(c.Callbacks())) == 0
        self.w, self.h = w, h
        self.write_fn = L.cdll.RE_image_write
        self.write_fn.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                                  ctypes.c_char_p, ctypes.c_int]

    def passes(self):
        out = {}
        for name in ("Combined", "Depth", "Cloud", "Shadow"):
            ch = ctypes.c_int()
            p = self.L.RE_render_pass(self.r, name.encode(), ctypes.byref(ch))
            out[name] = np.ctypeslib.as_array(p, shape=(self.h, self.w, ch.value))
        return out

    def write(self, path, fmt):
        err = ctypes.create_string_buffer(2048)
        st = self.write_fn(self.r, str(path).encode(), fmt, err, len(err))
        assert st == 0, err.value.decode()

    def free(self):
        self.L.RE_render_free(self.r)
        self.L.RE_scene_free(self.sp)


def random_values(rng, kind, shape):
    if kind == "few":  # values of the reported case: long runs, short streams
        return rng.choice(np.float32([0, 1, 467, 1e10, 0.5]), size=shape)
    if kind == "normal":
        return rng.normal(0, 100, shape).astype(np.float32)
    # incompressible: random bits, non-finite patterns redrawn as finite
    bits = rng.integers(0, 2 ** 32, size=shape, dtype=np.uint64).astype(np.uint32)
    v = bits.view(np.float32)
    return np.where(np.isfinite(v), v, np.float32(1.5))


def expected_bits(v, half):
    """The stored bits: float as is; half rounded to nearest even from the
    value clamped to half's largest finite 65504 (RE_image_write's contract)."""
    if not half:
        return v.astype(np.float32).view(np.uint32)
    return np.clip(v, -65504, 65504).astype(np.float16).view(np.uint16)


SIZES = [(1, 1), (1, 2), (2, 1), (3, 1), (1, 17), (5, 3), (17, 16), (16, 17), (33, 2), (64, 40)]


@pytest.mark.parametrize("fmt", ["EXR", "EXR_HALF"])
def test_exr_reads_back_bit_for_bit(tmp_path, fmt):
    """Random images of many sizes, 1 x 1 among them, written and read back
    by OpenEXR's C++ reader (oiiotool): every channel bit for bit.  Fails
    without the chunks stored raw when ZIP does not shrink them (2 of the
    100 1 x 1 float images of few values did, R 1e10 read as -1.7e-27)."""
    c = relib.capi()
    code = c.IMAGE_EXR_HALF if fmt == "EXR_HALF" else c.IMAGE_EXR_FLOAT
    half = fmt == "EXR_HALF"
    rng = np.random.default_rng(22)
    cases = [((1, 1), k) for k in ["few", "normal", "bits"] * 100]
    cases += [(wh, k) for wh in SIZES for k in ("few", "normal", "bits")]
    writers, wants, cmd = {}, [], ["oiiotool"]
    try:
        for n, ((w, h), kind) in enumerate(cases):
            wr = writers.get((w, h)) or writers.setdefault((w, h), Writer(w, h))
            want = {}
            for name, arr in wr.passes().items():
                arr[...] = random_values(rng, kind, arr.shape)
                want[name] = arr[::-1].copy()  # passes bottom row first, EXR top first
            wr.write(tmp_path / f"t{n}.exr", code)
            wants.append(want)
            cmd += [str(tmp_path / f"t{n}.exr"), "-o", str(tmp_path / f"u{n}.exr")]
    finally:
        for wr in writers.values():
            wr.free()
    # one oiiotool run reads every file and writes it again uncompressed
    subprocess.run(cmd[:1] + ["--compression", "none"] + cmd[1:], check=True,
                   capture_output=True)
    bad = []
    for n, ((w, h), kind) in enumerate(cases):
        got = read_uncompressed_exr(tmp_path / f"u{n}.exr")
        assert sorted(got) == sorted(n for _, _, n in exr_channel_names())
        for pname, i, cname in exr_channel_names():
            ptype, bits = got[cname]
            assert ptype == (1 if half else 2), (cname, ptype)
            want = wants[n][pname][..., i]
            if not np.array_equal(bits, expected_bits(want, half)):
                bad.append(f"case {n} {w}x{h} {kind} channel {cname}: {want.ravel()[:4]} "
                           f"read back {bits.view(np.float16 if half else np.float32).ravel()[:4]}")
    assert not bad, f"{len(bad)} channels differ:\n" + "\n".join(bad[:20])
