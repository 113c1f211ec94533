#!/usr/bin/python3
"""Looking at a screenshot as a person would, for tests/cli_animate.sh: decode a PNG (8-bit RGB or
RGBA, not interlaced, as chromium --screenshot writes it) with zlib and struct only, and say
whether it shows something.

  anim_png.py check FILE [MIN_COLOURS [Y0 Y1]]
                                        exit 1 when the image (its rows Y0 to Y1, the drawing
                                        below the page's controls) is blank: one colour almost
                                        everywhere (the spread of its pixels' values is tiny)
                                        or fewer than MIN_COLOURS distinct colours (default 8)
  anim_png.py differ A B [MIN_FRACTION] exit 1 unless at least MIN_FRACTION (default 0.002) of
                                        the pixels differ between A and B (the same size)
"""
import struct
import sys
import zlib


def decode(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, head = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, colour, _, _, interlace = head
    if depth != 8 or colour not in (2, 6) or interlace:
        raise SystemExit(f"{path}: depth {depth} colour type {colour} interlace {interlace}: "
                         "not an 8-bit RGB(A) image")
    bpp = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    pixels = [r[x * bpp:x * bpp + 3] for r in rows for x in range(w)]
    return w, h, pixels


def main():
    cmd = sys.argv[1]
    if cmd == "check":
        w, h, px = decode(sys.argv[2])
        want = int(sys.argv[3]) if len(sys.argv) > 3 else 8
        if len(sys.argv) > 5:
            y0, y1 = int(sys.argv[4]), min(int(sys.argv[5]), h)
            px, h = px[y0 * w:y1 * w], y1 - y0
        grey = [(p[0] + p[1] + p[2]) / 3 for p in px]
        mean = sum(grey) / len(grey)
        var = sum((g - mean) ** 2 for g in grey) / len(grey)
        colours = len(set(px))
        print(f"{sys.argv[2]}: {w}x{h}, {colours} colours, grey mean {mean:.1f} variance {var:.1f}")
        if var < 1.0 or colours < want:
            print(f"FAIL: {sys.argv[2]} is blank")
            return 1
        return 0
    if cmd == "differ":
        wa, ha, a = decode(sys.argv[2])
        wb, hb, b = decode(sys.argv[3])
        frac = float(sys.argv[4]) if len(sys.argv) > 4 else 0.002
        if (wa, ha) != (wb, hb):
            print(f"FAIL: {sys.argv[2]} is {wa}x{ha}, {sys.argv[3]} {wb}x{hb}")
            return 1
        n = sum(1 for p, q in zip(a, b) if p != q)
        print(f"{n} of {len(a)} pixels differ ({n / len(a):.4f})")
        if n < frac * len(a):
            print(f"FAIL: {sys.argv[2]} and {sys.argv[3]} show the same picture")
            return 1
        return 0
    raise SystemExit(__doc__)


sys.exit(main())
