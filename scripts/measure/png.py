"""PNG reading and writing (8-bit RGB, non-interlaced: what paprsek writes) with the standard
library, for the image strips and error statistics of the measurement scripts."""
import struct
import zlib


def png_read(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat = 8, b""
    while pos < len(data):
        n, typ = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if typ == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour == 2 and interlace == 0, path
        elif typ == b"IDAT":
            idat += body
    raw, stride, rows, prev, i = zlib.decompress(idat), 3 * w, [], bytearray(3 * w), 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - 3] if x >= 3 else 0
            b, c = prev[x], (prev[x - 3] if x >= 3 else 0)
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, rows


def png_write(path, w, h, rows):
    def chunk(t, b):
        return struct.pack(">I", len(b)) + t + b + struct.pack(">I", zlib.crc32(t + b) & 0xffffffff)
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def png_grid(path, grid, gap=4):
    """grid: rows of PNG paths (equal sizes), written side by side with white gaps."""
    imgs = [[png_read(p) for p in row] for row in grid]
    w, h = imgs[0][0][0], imgs[0][0][1]
    cols = len(grid[0])
    W, H = cols * w + (cols - 1) * gap, len(grid) * h + (len(grid) - 1) * gap
    white = bytearray(b"\xff" * 3 * gap)
    rows = []
    for r, row in enumerate(imgs):
        if r:
            rows += [bytearray(b"\xff" * 3 * W) for _ in range(gap)]
        for y in range(h):
            line = bytearray()
            for c, img in enumerate(row):
                line += (white if c else b"") + img[2][y]
            rows.append(line)
    png_write(path, W, H, rows)
