"""Triangle meshes for the glTF scene generators (standard library only): boxes, grids, lathed
profiles (spheres, cylinders, vases, bowls, lamp shades), transforms and merging.

Every shape is wound counter-clockwise seen from outside (glTF's front face) and its vertex
normals point to that side; `check(mesh)` verifies it triangle by triangle. UVs are in metres
times `uv_scale` unless a shape says otherwise, so a texture tiles by world size.
"""
import math
from array import array


class Mesh:
    def __init__(self):
        self.pos = array("f")
        self.nrm = array("f")
        self.uv = array("f")
        self.idx = array("I")

    @property
    def vertex_count(self):
        return len(self.pos) // 3

    @property
    def triangle_count(self):
        return len(self.idx) // 3

    def vertex(self, p, n, uv):
        self.pos.extend(p)
        ln = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
        self.nrm.extend((n[0] / ln, n[1] / ln, n[2] / ln))
        self.uv.extend(uv)
        return self.vertex_count - 1

    def tri(self, a, b, c):
        self.idx.extend((a, b, c))

    def quad(self, a, b, c, d):
        """Two triangles a b c, a c d (a b c d counter-clockwise from the front)."""
        self.idx.extend((a, b, c, a, c, d))

    def extend(self, other):
        base = self.vertex_count
        self.pos.extend(other.pos)
        self.nrm.extend(other.nrm)
        self.uv.extend(other.uv)
        self.idx.extend(i + base for i in other.idx)
        return self


def merge(*meshes):
    m = Mesh()
    for x in meshes:
        m.extend(x)
    return m


def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def grid(origin, edge_u, edge_v, nu=1, nv=1, uv_scale=1.0, uv_size=None):
    """A parallelogram origin + s edge_u + t edge_v, nu x nv cells; its front (normal
    edge_u x edge_v) is the side from which edge_u turns counter-clockwise to edge_v. UVs:
    s |edge_u| and t |edge_v| in metres x uv_scale (v grows along edge_v), or (s, t) x uv_size."""
    m = Mesh()
    n = _cross(edge_u, edge_v)
    lu = math.sqrt(_dot(edge_u, edge_u))
    lv = math.sqrt(_dot(edge_v, edge_v))
    for j in range(nv + 1):
        t = j / nv
        for i in range(nu + 1):
            s = i / nu
            p = tuple(origin[k] + s * edge_u[k] + t * edge_v[k] for k in range(3))
            if uv_size:
                uv = (s * uv_size[0], t * uv_size[1])
            else:
                uv = (s * lu * uv_scale, t * lv * uv_scale)
            m.vertex(p, n, uv)
    for j in range(nv):
        for i in range(nu):
            a = j * (nu + 1) + i
            m.quad(a, a + 1, a + nu + 2, a + nu + 1)
    return m


def box(size, center=(0.0, 0.0, 0.0), uv_scale=1.0):
    """An axis-aligned box (24 vertices, flat faces)."""
    sx, sy, sz = (s / 2 for s in size)
    cx, cy, cz = center
    faces = [  # origin, edge_u, edge_v with edge_u x edge_v outward
        ((cx + sx, cy - sy, cz + sz), (0, 0, -2 * sz), (0, 2 * sy, 0)),   # +x
        ((cx - sx, cy - sy, cz - sz), (0, 0, 2 * sz), (0, 2 * sy, 0)),    # -x
        ((cx - sx, cy + sy, cz + sz), (2 * sx, 0, 0), (0, 0, -2 * sz)),   # +y
        ((cx - sx, cy - sy, cz - sz), (2 * sx, 0, 0), (0, 0, 2 * sz)),    # -y
        ((cx - sx, cy - sy, cz + sz), (2 * sx, 0, 0), (0, 2 * sy, 0)),    # +z
        ((cx + sx, cy - sy, cz - sz), (-2 * sx, 0, 0), (0, 2 * sy, 0)),   # -z
    ]
    return merge(*(grid(o, u, v, uv_scale=uv_scale) for o, u, v in faces))


def lathe(profile, segments, center=(0.0, 0.0, 0.0), uv_scale=None, close_top=False,
          close_bottom=False, smooth=True):
    """A surface of revolution about +y through `center`: `profile` is a list of (radius,
    height) from bottom to top; the outside is the side the profile's outward normal
    (dy, -dr) points to (a profile going up with radius > 0 faces away from the axis). Points
    with radius 0 become poles. UV: u around (0..1), v along the profile's length (metres x
    uv_scale, or 0..1 without). close_top/close_bottom add flat discs."""
    m = Mesh()
    cx, cy, cz = center
    # profile normals: per point, the average of the adjacent segments' normals
    seg_n = []
    for (r0, y0), (r1, y1) in zip(profile, profile[1:]):
        dr, dy = r1 - r0, y1 - y0
        ln = math.hypot(dr, dy)
        seg_n.append((dy / ln, -dr / ln))
    lengths = [0.0]
    for (r0, y0), (r1, y1) in zip(profile, profile[1:]):
        lengths.append(lengths[-1] + math.hypot(r1 - r0, y1 - y0))
    total = lengths[-1]

    def ring(k, nrad, ny):
        rows = []
        r, y = profile[k]
        v = lengths[k] * uv_scale if uv_scale else lengths[k] / total
        for i in range(segments + 1):
            a = 2 * math.pi * i / segments
            ca, sa = math.cos(a), math.sin(a)
            if i == segments:
                ca, sa = 1.0, 0.0
            n = (nrad * ca, ny, -nrad * sa)
            rows.append(m.vertex((cx + r * ca, cy + y, cz - r * sa), n, (i / segments, v)))
        return rows

    if smooth:
        rings = []
        for k in range(len(profile)):
            if k == 0:
                nr, ny = seg_n[0]
            elif k == len(profile) - 1:
                nr, ny = seg_n[-1]
            else:
                nr = seg_n[k - 1][0] + seg_n[k][0]
                ny = seg_n[k - 1][1] + seg_n[k][1]
            if profile[k][0] == 0.0:  # a pole: the normal along the axis
                nr, ny = 0.0, (1.0 if k == len(profile) - 1 else -1.0)
            rings.append(ring(k, nr, ny))
        pairs = [(rings[k], rings[k + 1]) for k in range(len(profile) - 1)]
    else:
        pairs = []
        for k in range(len(profile) - 1):
            nr, ny = seg_n[k]
            pairs.append((ring(k, nr, ny), ring(k + 1, nr, ny)))
    for k, (lo, hi) in enumerate(pairs):
        r_lo, r_hi = profile[k][0], profile[k + 1][0]
        for i in range(segments):
            a, b, c, d = lo[i], lo[i + 1], hi[i + 1], hi[i]
            if r_lo == 0.0:
                m.tri(a, c, d)
            elif r_hi == 0.0:
                m.tri(a, b, d)
            else:
                m.quad(a, b, c, d)
    for close, k, ny in ((close_bottom, 0, -1.0), (close_top, len(profile) - 1, 1.0)):
        if not close:
            continue
        r, y = profile[k]
        centre = m.vertex((cx, cy + y, cz), (0.0, ny, 0.0), (0.5, 0.5))
        rim = []
        for i in range(segments):
            a = 2 * math.pi * i / segments
            rim.append(m.vertex((cx + r * math.cos(a), cy + y, cz - r * math.sin(a)), (0.0, ny, 0.0),
                                (0.5 + 0.5 * math.cos(a), 0.5 + 0.5 * math.sin(a))))
        for i in range(segments):
            a, b = rim[i], rim[(i + 1) % segments]
            if ny > 0:
                m.tri(centre, a, b)
            else:
                m.tri(centre, b, a)
    return m


def sphere(radius, segments=48, rings=24, center=(0.0, 0.0, 0.0)):
    profile = [(radius * math.sin(math.pi * k / rings), -radius * math.cos(math.pi * k / rings))
               for k in range(rings + 1)]
    profile[0] = (0.0, -radius)
    profile[-1] = (0.0, radius)
    return lathe(profile, segments, center)


def cylinder(radius, height, segments=32, center_base=(0.0, 0.0, 0.0), caps=True):
    """A closed cylinder standing on center_base (flat caps, smooth side)."""
    side = lathe([(radius, 0.0), (radius, height)], segments, center_base,
                 close_top=caps, close_bottom=caps)
    return side


def transform(mesh, matrix):
    """A copy of `mesh` under a 3x4 row-major affine matrix [[a, b, c, tx], ...]; normals by the
    inverse transpose (renormalised); a mirroring matrix reverses the winding."""
    (a, b, c, tx), (d, e, f, ty), (g, h, i, tz) = matrix
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    inv_t = ((e * i - f * h, f * g - d * i, d * h - e * g),
             (c * h - b * i, a * i - c * g, b * g - a * h),
             (b * f - c * e, c * d - a * f, a * e - b * d))  # cofactors: inverse transpose x det
    out = Mesh()
    p, n = mesh.pos, mesh.nrm
    for k in range(0, len(p), 3):
        x, y, z = p[k], p[k + 1], p[k + 2]
        nx, ny, nz = n[k], n[k + 1], n[k + 2]
        q = (a * x + b * y + c * z + tx, d * x + e * y + f * z + ty, g * x + h * y + i * z + tz)
        m = tuple(r[0] * nx + r[1] * ny + r[2] * nz for r in inv_t)
        if det < 0:
            m = tuple(-v for v in m)
        out.vertex(q, m, mesh.uv[2 * (k // 3):2 * (k // 3) + 2])
    if det < 0:
        for k in range(0, len(mesh.idx), 3):
            out.idx.extend((mesh.idx[k], mesh.idx[k + 2], mesh.idx[k + 1]))
    else:
        out.idx.extend(mesh.idx)
    return out


def translate(mesh, t):
    return transform(mesh, ((1, 0, 0, t[0]), (0, 1, 0, t[1]), (0, 0, 1, t[2])))


def rotate_y(mesh, angle, t=(0.0, 0.0, 0.0)):
    c, s = math.cos(angle), math.sin(angle)
    return transform(mesh, ((c, 0, s, t[0]), (0, 1, 0, t[1]), (-s, 0, c, t[2])))


def check(mesh, name="mesh", tolerance=0.0):
    """Every triangle's winding normal agrees with its vertices' normals (dot > tolerance for
    their mean), no degenerate triangles. Raises ValueError."""
    p, n, idx = mesh.pos, mesh.nrm, mesh.idx
    for k in range(0, len(idx), 3):
        a, b, c = idx[k], idx[k + 1], idx[k + 2]
        pa, pb, pc = (tuple(p[3 * v:3 * v + 3]) for v in (a, b, c))
        g = _cross(_sub(pb, pa), _sub(pc, pa))
        if _dot(g, g) == 0.0:
            raise ValueError(f"{name}: triangle {k // 3} is degenerate")
        nm = tuple(n[3 * a + j] + n[3 * b + j] + n[3 * c + j] for j in range(3))
        if _dot(g, nm) <= tolerance:
            raise ValueError(f"{name}: triangle {k // 3} is wound against its normals")
