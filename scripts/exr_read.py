"""A minimal OpenEXR reader, Python 3 standard library only (for scripts/compare_cycles.py).

Reads single-part scanline files (what paprsek and Blender write) with NONE, RLE, ZIPS or ZIP
compression and HALF, FLOAT or UINT channels; PIZ, PXR24, B44 and DWA are refused with a
message (write with `--exr-compression zip` / Blender's exr_codec 'ZIP').

    img = read_exr("a.exr")
    img.width, img.height, img.channels["R"]   # array('f') rows from the top
    img.attributes["seconds"]                  # string attributes (paprsek's metadata)
"""
import struct
import zlib
from array import array
from itertools import accumulate

_COMPRESSION = {0: "none", 1: "rle", 2: "zips", 3: "zip", 4: "piz", 5: "pxr24", 6: "b44",
                7: "b44a", 8: "dwaa", 9: "dwab"}
_LINES = {0: 1, 1: 1, 2: 1, 3: 16}
_BYTES = {0: 4, 1: 2, 2: 4}  # UINT, HALF, FLOAT


class ExrError(ValueError):
    pass


class ExrImage:
    def __init__(self, width, height, channels, attributes, compression):
        self.width, self.height = width, height
        self.channels = channels        # name -> array('f') of width * height, top row first
        self.attributes = attributes    # name -> str (string attributes) or raw bytes
        self.compression = compression

    def rgb(self, prefix=""):
        """The (R, G, B) arrays of a layer ("" for the unnamed one)."""
        p = prefix + "." if prefix else ""
        try:
            return tuple(self.channels[p + c] for c in "RGB")
        except KeyError:
            raise ExrError(f"no {p}R/G/B channels (have {sorted(self.channels)})") from None


def _cstr(buf, pos):
    end = buf.index(b"\x00", pos)
    return buf[pos:end].decode("latin-1"), end + 1


def _undo_zip_rle_transform(data):
    """The predictor (delta coding, +128 bias) and the even/odd byte split ZIP and RLE apply."""
    if not data:
        return data
    t = bytes(accumulate(data, lambda a, b: (a + b - 128) & 0xFF))
    half = (len(t) + 1) // 2
    out = bytearray(len(t))
    out[0::2] = t[:half]
    out[1::2] = t[half:]
    return bytes(out)


def _rle_decode(data, expected):
    out = bytearray()
    i = 0
    while i < len(data):
        n = struct.unpack_from("b", data, i)[0]
        i += 1
        if n < 0:
            out += data[i:i - n]
            i -= n
        else:
            out += data[i:i + 1] * (n + 1)
            i += 1
    if len(out) != expected:
        raise ExrError(f"RLE block decodes to {len(out)} bytes, expected {expected}")
    return bytes(out)


def read_exr(path):
    with open(path, "rb") as f:
        buf = f.read()
    magic, version = struct.unpack_from("<II", buf, 0)
    if magic != 20000630:
        raise ExrError(f"{path}: not an OpenEXR file")
    if version & 0x200 or version & 0x1000 or version & 0x800:
        raise ExrError(f"{path}: tiled, multi-part or deep files are not supported")
    pos = 8
    attrs, raw = {}, {}
    while True:
        name, pos = _cstr(buf, pos)
        if not name:
            break
        typ, pos = _cstr(buf, pos)
        (size,) = struct.unpack_from("<i", buf, pos)
        pos += 4
        value = buf[pos:pos + size]
        pos += size
        raw[name] = (typ, value)
        if typ == "string":
            attrs[name] = value.decode("utf-8", "replace")
        else:
            attrs[name] = value
    chans = []
    typ, value = raw["channels"]
    p = 0
    while True:
        name, p = _cstr(value, p)
        if not name:
            break
        ptype, _plinear, xs, ys = struct.unpack_from("<iB3xii", value, p)
        p += 16
        if xs != 1 or ys != 1:
            raise ExrError(f"{path}: channel {name} is subsampled")
        chans.append((name, ptype))
    comp = raw["compression"][1][0]
    if comp not in _LINES:
        raise ExrError(f"{path}: {_COMPRESSION.get(comp, comp)} compression is not supported "
                       "(write zip, zips, rle or none)")
    xmin, ymin, xmax, ymax = struct.unpack("<iiii", raw["dataWindow"][1])
    width, height = xmax - xmin + 1, ymax - ymin + 1
    lines = _LINES[comp]
    nblocks = (height + lines - 1) // lines
    offsets = struct.unpack_from(f"<{nblocks}Q", buf, pos)
    row_bytes = sum(_BYTES[t] for _, t in chans) * width
    planes = {name: bytearray() for name, _ in chans}
    blocks = []
    for off in offsets:
        y, size = struct.unpack_from("<ii", buf, off)
        blocks.append((y, buf[off + 8:off + 8 + size]))
    blocks.sort()
    for y, data in blocks:
        n = min(lines, ymax + 1 - y)
        expected = row_bytes * n
        if len(data) < expected:
            if comp in (2, 3):
                data = _undo_zip_rle_transform(zlib.decompress(data))
            elif comp == 1:
                data = _undo_zip_rle_transform(_rle_decode(data, expected))
            else:
                raise ExrError(f"{path}: short uncompressed block at y={y}")
        if len(data) != expected:
            raise ExrError(f"{path}: block at y={y} has {len(data)} bytes, expected {expected}")
        p = 0
        for _ in range(n):
            for name, t in chans:
                k = _BYTES[t] * width
                planes[name] += data[p:p + k]
                p += k
    channels = {}
    for name, t in chans:
        b = bytes(planes[name])
        if t == 2:
            a = array("f")
            a.frombytes(b)
            if struct.pack("=H", 1) != b"\x01\x00":
                a.byteswap()
        elif t == 1:
            a = array("f", struct.unpack(f"<{len(b) // 2}e", b))
        else:
            a = array("f", struct.unpack(f"<{len(b) // 4}I", b))
        channels[name] = a
    return ExrImage(width, height, channels, attrs, _COMPRESSION[comp])
