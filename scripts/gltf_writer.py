"""A small glTF 2.0 writer (binary .glb) for the scene generators, standard library only.

    from gltf_writer import Gltf, png_bytes
    g = Gltf("make_x.py")
    pos = g.accessor(array("f", [...]), "VEC3", target=ARRAY_BUFFER)   # min/max computed
    idx = g.indices(array("I", [...]), vertex_count=3)
    mat = g.material({"name": "white", "pbrMetallicRoughness": {...}})
    mesh = g.mesh("tri", [g.primitive({"POSITION": pos}, idx, mat)])
    g.node({"name": "tri", "mesh": mesh}, root=True)
    stats = g.write_glb("out.glb")

Binary data goes to a temporary file beside the output as it is added (a generator never holds
the whole buffer), and `write_glb` streams it after the JSON chunk. Every accessor gets its
min/max from its data (the spec requires them for POSITION; we give them everywhere), views
and accessors are aligned to their component size (4 bytes here), index data is checked
against the vertex count, normals and tangents for unit length, floats for finiteness, and
`validate` checks every index in the JSON (meshes, materials, textures, images, samplers,
nodes, cameras, lights), that the node graph is a forest, and fills extensionsUsed.
"""
import json
import math
import os
import shutil
import struct
import tempfile
import zlib
from array import array

ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963

# component types
BYTE, UNSIGNED_BYTE, SHORT, UNSIGNED_SHORT, UNSIGNED_INT, FLOAT = 5120, 5121, 5122, 5123, 5125, 5126
_TYPECODE = {"f": FLOAT, "I": UNSIGNED_INT, "H": UNSIGNED_SHORT, "B": UNSIGNED_BYTE,
             "h": SHORT, "b": BYTE}
_SIZE = {FLOAT: 4, UNSIGNED_INT: 4, UNSIGNED_SHORT: 2, SHORT: 2, UNSIGNED_BYTE: 1, BYTE: 1}
_NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}

# sampler constants
NEAREST, LINEAR = 9728, 9729
LINEAR_MIPMAP_LINEAR = 9987
REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT = 10497, 33071, 33648

if array("I").itemsize != 4 or array("H").itemsize != 2 or array("f").itemsize != 4:
    raise RuntimeError("gltf_writer needs 4-byte 'I' and 'f' and 2-byte 'H' arrays")


class GltfError(ValueError):
    pass


def _le(a):
    """The bytes of an array in little-endian order."""
    if struct.pack("=H", 1) == b"\x01\x00":
        return a.tobytes()
    b = array(a.typecode, a)
    b.byteswap()
    return b.tobytes()


def png_bytes(width, height, channels, pixels, level=9, filter_type=2):
    """A PNG (8 bits per channel; 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA) of `pixels`: bytes of
    width * height * channels, rows from the top. Every row gets the same filter: 0 none or
    2 up (each byte minus the one above it: smooth and row-repeating textures compress
    better). Deterministic: the same pixels give the same bytes (for a given zlib)."""
    colour_type = {1: 0, 2: 4, 3: 2, 4: 6}[channels]
    stride = width * channels
    if len(pixels) != stride * height:
        raise GltfError(f"png: {len(pixels)} bytes for {width} x {height} x {channels}")
    if filter_type not in (0, 2):
        raise GltfError(f"png: filter type {filter_type} (0 or 2 only)")
    pixels = bytes(pixels)
    rows = []
    prev = None
    for y in range(height):
        row = pixels[y * stride:(y + 1) * stride]
        if filter_type == 2 and prev is not None:
            rows.append(b"\x02" + _sub_bytes(row, prev))
        else:
            rows.append((b"\x02" if filter_type == 2 else b"\x00") + row)
        prev = row
    raw = b"".join(rows)

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) +
            chunk(b"IDAT", zlib.compress(raw, level)) + chunk(b"IEND", b""))


_BIAS = {}


def _spread(b):
    """The bytes of b as the low bytes of big-endian 16-bit words, as one integer."""
    w = bytearray(2 * len(b))
    w[1::2] = b
    return int.from_bytes(w, "big")


def _sub_bytes(a, b):
    """(a - b) mod 256 bytewise, with big-integer arithmetic (C speed, no per-byte loop):
    each byte sits in a 16-bit word with 256 added, so no difference borrows from the next."""
    n = len(a)
    if n not in _BIAS:
        _BIAS[n] = int.from_bytes(b"\x01\x00" * n, "big")
    d = _spread(a) + _BIAS[n] - _spread(b)
    return d.to_bytes(2 * n, "big")[1::2]


def quat_axis_angle(axis, angle):
    """A unit quaternion [x, y, z, w] for a rotation by `angle` radians about `axis`."""
    n = math.sqrt(sum(c * c for c in axis))
    s = math.sin(angle / 2) / n
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2)]


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return [aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz]


def quat_look(forward, up=(0.0, 1.0, 0.0)):
    """The rotation [x, y, z, w] taking a camera's -Z to `forward` and +Y towards `up`."""
    def norm(v):
        n = math.sqrt(sum(c * c for c in v))
        return [c / n for c in v]

    def cross(a, b):
        return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

    z = norm([-c for c in forward])  # the camera's +Z (it looks along -Z)
    x = norm(cross(up, z))
    y = cross(z, x)
    # rotation matrix columns x, y, z -> quaternion
    m00, m01, m02 = x[0], y[0], z[0]
    m10, m11, m12 = x[1], y[1], z[1]
    m20, m21, m22 = x[2], y[2], z[2]
    tr = m00 + m11 + m22
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2
        q = [0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2
        q = [(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2
        q = [(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s]
    n = math.sqrt(sum(c * c for c in q))
    return [c / n + 0.0 for c in q]  # + 0.0: no -0.0 in the file


class Gltf:
    def __init__(self, generator, tmp_dir=None, copyright=None):
        self.doc = {"asset": {"version": "2.0", "generator": generator}}
        if copyright:
            self.doc["asset"]["copyright"] = copyright
        self._bin = tempfile.TemporaryFile(dir=tmp_dir)
        self._bin_len = 0
        self.decoded = {"positions": 0, "normals": 0, "uvs": 0, "tangents": 0, "colors": 0,
                        "indices": 0, "texels": 0}
        self.counts = {"triangles": 0, "vertices": 0, "images": 0, "image_bytes": 0}
        self._accessor_views = {}

    # ---- the binary chunk -------------------------------------------------------------
    def _list(self, key):
        return self.doc.setdefault(key, [])

    def _append(self, key, obj):
        lst = self._list(key)
        lst.append(obj)
        return len(lst) - 1

    def buffer_view(self, data, target=None, byte_stride=None, name=None):
        """Appends `data` (bytes) to the binary chunk at a 4-byte aligned offset."""
        pad = (-self._bin_len) % 4
        if pad:
            self._bin.write(b"\x00" * pad)
            self._bin_len += pad
        view = {"buffer": 0, "byteOffset": self._bin_len, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        if byte_stride is not None:
            view["byteStride"] = byte_stride
        if name:
            view["name"] = name
        self._bin.write(data)
        self._bin_len += len(data)
        return self._append("bufferViews", view)

    def accessor(self, data, type_, target=ARRAY_BUFFER, normalized=False, name=None,
                 kind=None):
        """An accessor (and its own buffer view) over an array.array; min/max from the data.
        `kind` names the decoded-size bucket it counts in (positions, normals, ...)."""
        comp = _TYPECODE[data.typecode]
        n = _NCOMP[type_]
        if len(data) == 0 or len(data) % n:
            raise GltfError(f"accessor {name}: {len(data)} values for {type_}")
        count = len(data) // n
        mins, maxs = [], []
        for c in range(n):
            column = data[c::n]  # a new array, built at C speed
            lo, hi = min(column), max(column)
            if comp == FLOAT and not (math.isfinite(lo) and math.isfinite(hi)):
                raise GltfError(f"accessor {name}: component {c} is not finite")
            mins.append(lo)
            maxs.append(hi)
        view = self.buffer_view(_le(data), target=target)
        acc = {"bufferView": view, "componentType": comp, "count": count, "type": type_,
               "min": mins, "max": maxs}
        if normalized:
            acc["normalized"] = True
        if name:
            acc["name"] = name
        if kind:
            self.decoded[kind] += len(data) * data.itemsize
        return self._append("accessors", acc)

    def positions(self, data, name=None):
        idx = self.accessor(data, "VEC3", name=name, kind="positions")
        self.counts["vertices"] += len(data) // 3
        return idx

    def normals(self, data, name=None, check_every=1):
        """Unit normals (checked on every `check_every`-th vector to within 1e-3)."""
        self._check_unit(data, 3, name or "normals", check_every)
        return self.accessor(data, "VEC3", name=name, kind="normals")

    def tangents(self, data, name=None):
        for i in range(0, len(data), 4):
            x, y, z, w = data[i:i + 4]
            if abs(x * x + y * y + z * z - 1) > 1e-3 or w not in (1.0, -1.0):
                raise GltfError(f"{name or 'tangents'}: tangent {i // 4} is not unit or w != +-1")
        return self.accessor(data, "VEC4", name=name, kind="tangents")

    def uvs(self, data, name=None):
        return self.accessor(data, "VEC2", name=name, kind="uvs")

    @staticmethod
    def _check_unit(data, n, name, every):
        step = n * max(1, every)
        for i in range(0, len(data), step):
            s = sum(data[i + k] * data[i + k] for k in range(n))
            if abs(s - 1.0) > 1e-3:
                raise GltfError(f"{name}: vector {i // n} has length {math.sqrt(s):.6f}")

    def indices(self, data, vertex_count, name=None):
        """Triangle indices (array 'I' or 'H'); narrowed to 16 bits when they fit."""
        if len(data) % 3:
            raise GltfError(f"indices {name}: {len(data)} is not a multiple of 3")
        if max(data) >= vertex_count:
            raise GltfError(f"indices {name}: index {max(data)} >= vertex count {vertex_count}")
        if data.typecode == "I" and vertex_count <= 65535:
            data = array("H", data)
        self.counts["triangles"] += len(data) // 3
        self.decoded["indices"] += (len(data) // 3) * 12  # a loader holds uint32 triples
        return self.accessor(data, "SCALAR", target=ELEMENT_ARRAY_BUFFER, name=name)

    # ---- the JSON objects ------------------------------------------------------------
    def primitive(self, attributes, indices, material=None):
        p = {"attributes": dict(attributes), "indices": indices, "mode": 4}
        if material is not None:
            p["material"] = material
        return p

    def mesh(self, name, primitives):
        return self._append("meshes", {"name": name, "primitives": primitives})

    def material(self, m):
        return self._append("materials", m)

    def image_png(self, png, name, width=None, height=None, channels=None):
        view = self.buffer_view(png)
        self.counts["images"] += 1
        self.counts["image_bytes"] += len(png)
        if width is None:  # read the IHDR
            width, height = struct.unpack(">II", png[16:24])
            channels = {0: 1, 4: 2, 2: 3, 6: 4}[png[25]]
        self.decoded["texels"] += width * height * 4  # a loader expands to RGBA8
        return self._append("images", {"name": name, "bufferView": view, "mimeType": "image/png"})

    def sampler(self, wrap_s=REPEAT, wrap_t=REPEAT, mag=LINEAR, min_=LINEAR_MIPMAP_LINEAR):
        s = {"magFilter": mag, "minFilter": min_, "wrapS": wrap_s, "wrapT": wrap_t}
        for i, old in enumerate(self.doc.get("samplers", [])):
            if old == s:
                return i
        return self._append("samplers", s)

    def texture(self, image, sampler=None):
        t = {"source": image}
        if sampler is not None:
            t["sampler"] = sampler
        return self._append("textures", t)

    def camera_perspective(self, name, yfov, aspect=None, znear=0.01, zfar=None):
        p = {"yfov": yfov, "znear": znear}
        if aspect is not None:
            p["aspectRatio"] = aspect
        if zfar is not None:
            p["zfar"] = zfar
        return self._append("cameras", {"name": name, "type": "perspective", "perspective": p})

    def light(self, light):
        ext = self.doc.setdefault("extensions", {}).setdefault("KHR_lights_punctual", {})
        lst = ext.setdefault("lights", [])
        lst.append(light)
        return len(lst) - 1

    def node(self, n, root=False):
        i = self._append("nodes", n)
        if root:
            self.doc.setdefault("scenes", [{"nodes": []}])
            self.doc["scenes"][0]["nodes"].append(i)
            self.doc["scene"] = 0
        return i

    def add_child(self, parent, child):
        self.doc["nodes"][parent].setdefault("children", []).append(child)

    # ---- checks and output -----------------------------------------------------------
    def validate(self):
        d = self.doc

        def count(key):
            return len(d.get(key, []))

        def check(cond, msg):
            if not cond:
                raise GltfError(msg)

        def ref(index, key, where):
            check(isinstance(index, int) and 0 <= index < count(key),
                  f"{where}: {key} index {index} out of range ({count(key)})")

        for i, v in enumerate(d.get("bufferViews", [])):
            check(v["byteOffset"] + v["byteLength"] <= self._bin_len, f"bufferViews[{i}] past the buffer")
        for i, a in enumerate(d.get("accessors", [])):
            ref(a["bufferView"], "bufferViews", f"accessors[{i}]")
            v = d["bufferViews"][a["bufferView"]]
            size = _SIZE[a["componentType"]] * _NCOMP[a["type"]]
            check(a.get("byteOffset", 0) + a["count"] * size <= v["byteLength"], f"accessors[{i}] past its view")
            check((v["byteOffset"] + a.get("byteOffset", 0)) % _SIZE[a["componentType"]] == 0,
                  f"accessors[{i}] misaligned")
            check(len(a["min"]) == len(a["max"]) == _NCOMP[a["type"]], f"accessors[{i}] min/max size")
        for i, m in enumerate(d.get("meshes", [])):
            for j, p in enumerate(m["primitives"]):
                where = f"meshes[{i}].primitives[{j}]"
                check("POSITION" in p["attributes"], f"{where}: no POSITION")
                n = d["accessors"][p["attributes"]["POSITION"]]["count"]
                for k, a in p["attributes"].items():
                    ref(a, "accessors", f"{where}.{k}")
                    check(d["accessors"][a]["count"] == n, f"{where}.{k}: count != POSITION's")
                ref(p["indices"], "accessors", f"{where}.indices")
                ia = d["accessors"][p["indices"]]
                check(ia["max"][0] < n, f"{where}: index {ia['max'][0]} >= {n} vertices")
                if "material" in p:
                    ref(p["material"], "materials", f"{where}.material")
                    mat = d["materials"][p["material"]]
                    for tex in _texture_infos(mat):
                        uv = f"TEXCOORD_{_tex_coord(tex)}"
                        check(uv in p["attributes"], f"{where}: material {mat.get('name')} reads {uv}")
                    if "normalTexture" in mat:
                        check("NORMAL" in p["attributes"], f"{where}: a normal map without NORMAL")
        for i, m in enumerate(d.get("materials", [])):
            for tex in _texture_infos(m):
                ref(tex["index"], "textures", f"materials[{i}]")
            f = m.get("pbrMetallicRoughness", {})
            for k in ("metallicFactor", "roughnessFactor"):
                check(0 <= f.get(k, 1) <= 1, f"materials[{i}].{k} outside [0, 1]")
            check(all(0 <= c <= 1 for c in f.get("baseColorFactor", [1] * 4)), f"materials[{i}] baseColorFactor")
            check(all(0 <= c <= 1 for c in m.get("emissiveFactor", [0] * 3)), f"materials[{i}] emissiveFactor")
        for i, t in enumerate(d.get("textures", [])):
            ref(t["source"], "images", f"textures[{i}]")
            if "sampler" in t:
                ref(t["sampler"], "samplers", f"textures[{i}]")
        lights = d.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
        parent = {}
        for i, n in enumerate(d.get("nodes", [])):
            where = f"nodes[{i}]"
            if "mesh" in n:
                ref(n["mesh"], "meshes", where)
            if "camera" in n:
                ref(n["camera"], "cameras", where)
            if "matrix" in n:
                check(len(n["matrix"]) == 16 and not any(k in n for k in ("translation", "rotation", "scale")),
                      f"{where}: matrix with TRS")
            if "rotation" in n:
                check(abs(sum(c * c for c in n["rotation"]) - 1) < 1e-6, f"{where}: rotation not unit")
            li = n.get("extensions", {}).get("KHR_lights_punctual", {}).get("light")
            if li is not None:
                check(0 <= li < len(lights), f"{where}: light {li} out of range")
            for c in n.get("children", []):
                ref(c, "nodes", where)
                check(c not in parent, f"nodes[{c}] has two parents")
                check(c != i, f"{where} is its own child")
                parent[c] = i
        for s in d.get("scenes", []):
            for r in s["nodes"]:
                ref(r, "nodes", "scene")
                check(r not in parent, f"scene root nodes[{r}] has a parent")
        for i in range(count("nodes")):  # no cycles: every chain of parents ends
            seen, j = set(), i
            while j in parent:
                check(j not in seen, f"nodes[{i}]: a cycle")
                seen.add(j)
                j = parent[j]
        used = set()
        _collect_extensions(d, used)
        if used:
            d["extensionsUsed"] = sorted(used)

    def write_glb(self, path):
        """Validates, then writes the GLB (header, JSON chunk padded with spaces, BIN chunk
        padded with zeros, each 4-byte aligned). Returns the file's size in bytes."""
        pad = (-self._bin_len) % 4
        if pad:
            self._bin.write(b"\x00" * pad)
            self._bin_len += pad
        if self._bin_len:
            self.doc["buffers"] = [{"byteLength": self._bin_len}]
        self.validate()
        js = json.dumps(self.doc, separators=(",", ":"), allow_nan=False).encode()
        js += b" " * ((-len(js)) % 4)
        total = 12 + 8 + len(js) + (8 + self._bin_len if self._bin_len else 0)
        tmp = path + ".tmp"
        with open(tmp, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, total))
            f.write(struct.pack("<I4s", len(js), b"JSON"))
            f.write(js)
            if self._bin_len:
                f.write(struct.pack("<I4s", self._bin_len, b"BIN\x00"))
                self._bin.seek(0)
                shutil.copyfileobj(self._bin, f, 1 << 22)
        os.replace(tmp, path)
        self._bin.close()
        return total

    def decoded_bytes(self):
        return sum(self.decoded.values())


def _texture_infos(m):
    out = []
    pbr = m.get("pbrMetallicRoughness", {})
    for k in ("baseColorTexture", "metallicRoughnessTexture"):
        if k in pbr:
            out.append(pbr[k])
    for k in ("normalTexture", "occlusionTexture", "emissiveTexture"):
        if k in m:
            out.append(m[k])
    for ext in m.get("extensions", {}).values():
        for k, v in ext.items():
            if k.endswith("Texture"):
                out.append(v)
    return out


def _tex_coord(tex):
    return tex.get("extensions", {}).get("KHR_texture_transform", {}).get("texCoord", tex.get("texCoord", 0))


def _collect_extensions(obj, used):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k == "extensions" and isinstance(v, dict):
                used.update(v.keys())
            _collect_extensions(v, used)
    elif isinstance(obj, list):
        for v in obj:
            _collect_extensions(v, used)


def read_glb_json(path):
    """The JSON chunk of a .glb (for checks and tools)."""
    with open(path, "rb") as f:
        magic, version, length = struct.unpack("<4sII", f.read(12))
        if magic != b"glTF" or version != 2:
            raise GltfError(f"{path}: not a glTF 2 binary")
        n, kind = struct.unpack("<I4s", f.read(8))
        if kind != b"JSON":
            raise GltfError(f"{path}: first chunk is not JSON")
        return json.loads(f.read(n))
