#!/usr/bin/env python3
"""Writes the small PNG files tests/io/image_test.cpp decodes, with the Python standard library only
(zlib + struct), so the encoder is independent of libpng. Each image's pixels follow a formula the
test recomputes: grey(x, y) = (x * 37 + y * 11) % 256 for 8-bit content.
Run: python3 tests/data/images/make_pngs.py tests/data/images"""
import struct
import sys
import zlib
from pathlib import Path


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def png(width, height, depth, colour, rows, interlace=0, extra=b""):
    head = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, interlace)
    raw = b"".join(b"\x00" + r for r in rows)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", head) + extra + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def grey(x, y):
    return (x * 37 + y * 11) % 256


def adam7_rows(width, height, pixel):
    # Adam7 passes: (x0, y0, dx, dy); each pass's sub-image is stored row by row.
    passes = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]
    out = []
    for x0, y0, dx, dy in passes:
        xs = range(x0, width, dx)
        for y in range(y0, height, dy):
            if len(xs):
                out.append(bytes(b for x in xs for b in pixel(x, y)))
    return out


def main(folder):
    d = Path(folder)
    w, h = 13, 7
    (d / "grey8.png").write_bytes(png(w, h, 8, 0, [bytes(grey(x, y) for x in range(w)) for y in range(h)]))
    (d / "grey16.png").write_bytes(
        png(w, h, 16, 0, [b"".join(struct.pack(">H", grey(x, y) * 256 + x) for x in range(w)) for y in range(h)]))
    # RGB with r = g = b: luminance is the grey value whatever the weights.
    (d / "rgb8.png").write_bytes(png(w, h, 8, 2, [bytes(v for x in range(w) for v in (grey(x, y),) * 3) for y in range(h)]))
    (d / "grey_alpha8.png").write_bytes(png(w, h, 8, 4, [bytes(v for x in range(w) for v in (grey(x, y), 128)) for y in range(h)]))
    palette = b"".join(bytes((i, i, i)) for i in range(256))
    (d / "palette8.png").write_bytes(
        png(w, h, 8, 3, [bytes(grey(x, y) for x in range(w)) for y in range(h)], extra=chunk(b"PLTE", palette)))
    # 1-bit grey: a checkerboard (0 or 255 after expansion).
    rows = []
    for y in range(h):
        bits = [(x + y) % 2 for x in range(w)]
        bits += [0] * (-len(bits) % 8)
        rows.append(bytes(int("".join(map(str, bits[i:i + 8])), 2) for i in range(0, len(bits), 8)))
    (d / "grey1.png").write_bytes(png(w, h, 1, 0, rows))
    (d / "interlaced8.png").write_bytes(png(w, h, 8, 0, adam7_rows(w, h, lambda x, y: (grey(x, y),)), interlace=1))
    full = png(w, h, 8, 0, [bytes(grey(x, y) for x in range(w)) for y in range(h)])
    (d / "truncated.png").write_bytes(full[: len(full) - 20])
    bad_crc = bytearray(full)
    bad_crc[40] ^= 0xFF  # inside the IDAT data: zlib or CRC failure
    (d / "corrupt.png").write_bytes(bytes(bad_crc))
    huge = struct.pack(">IIBBBBB", 100000, 10, 8, 0, 0, 0, 0)
    (d / "huge.png").write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", huge) + chunk(b"IEND", b""))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
