"""Checks the live page's screenshot and DOM (scripts/live_page.sh).

  python3 scripts/check_page.py PAGE.png PAGE.html

The screenshot must show the first three robots' colours (the page's palette: #e6194b,
#3cb44b, #4363d8), each on at least 20 pixels; the DOM must hold exactly one fleet (the
key's own, while a second key's fleet runs beside it) with a status line of its steps.
"""
import re
import struct
import sys
import zlib

COLOURS = {"#e6194b": (0xE6, 0x19, 0x4B), "#3cb44b": (0x3C, 0xB4, 0x4B), "#4363d8": (0x43, 0x63, 0xD8)}


def pixels(path):
    """The RGB pixels of an 8-bit RGB or RGBA, non-interlaced PNG, row by row."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    pos, idat, head = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            head = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    width, height, depth, ctype, _, _, interlace = head
    if depth != 8 or ctype not in (2, 6) or interlace:
        sys.exit(f"{path}: an 8-bit RGB(A) non-interlaced PNG is needed")
    bpp = 3 if ctype == 2 else 4
    raw, stride, prev, out = zlib.decompress(idat), width * bpp, bytearray(width * bpp), []
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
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
        out.append(line)
        prev = line
    return width, height, bpp, out


def main():
    png, html = sys.argv[1], sys.argv[2]
    width, height, bpp, rows = pixels(png)
    counts = dict.fromkeys(COLOURS, 0)
    for line in rows:
        for x in range(width):
            r, g, b = line[x * bpp], line[x * bpp + 1], line[x * bpp + 2]
            for name, (cr, cg, cb) in COLOURS.items():
                if abs(r - cr) <= 8 and abs(g - cg) <= 8 and abs(b - cb) <= 8:
                    counts[name] += 1
    dom = open(html, encoding="utf-8", errors="replace").read()
    fleets = len(re.findall(r'class="fleet"', dom))
    robots = re.findall(r"robots (\d+)", dom)
    print(f"live page: {width}x{height} screenshot, robot colour pixels {counts}; "
          f"{fleets} fleet on the page, robots {robots}")
    bad = [name for name, n in counts.items() if n < 20]
    if bad:
        sys.exit(f"live page: the robots' colours {bad} are not in the screenshot")
    if fleets != 1:
        sys.exit(f"live page: {fleets} fleets shown for one key's one fleet")
    if robots != ["5"]:
        sys.exit(f"live page: the status line shows robots {robots}, not 5")


if __name__ == "__main__":
    main()
