"""The pinhole camera of paprsek's scene format, for the scripts that place image regions:
project(p) gives the image position of a world point as fractions (0, 0) = top-left."""
import math


def _sub(a, b): return [a[i] - b[i] for i in range(3)]
def _dot(a, b): return sum(a[i] * b[i] for i in range(3))
def _cross(a, b): return [a[1]*b[2] - a[2]*b[1], a[2]*b[0] - a[0]*b[2], a[0]*b[1] - a[1]*b[0]]


def _norm(a):
    n = math.sqrt(_dot(a, a))
    return [x / n for x in a]


class Pinhole:
    def __init__(self, eye, look_at, vfov_deg, width, height, up=(0.0, 1.0, 0.0)):
        self.eye = list(eye)
        self.forward = _norm(_sub(look_at, eye))
        self.right = _norm(_cross(self.forward, list(up)))
        self.up = _cross(self.right, self.forward)
        self.tan_y = math.tan(math.radians(vfov_deg) / 2)
        self.tan_x = self.tan_y * width / height

    def project(self, p):
        d = _sub(p, self.eye)
        z = _dot(d, self.forward)
        return ((_dot(d, self.right) / z / self.tan_x + 1) / 2,
                (1 - _dot(d, self.up) / z / self.tan_y) / 2)
