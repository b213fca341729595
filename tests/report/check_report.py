#!/usr/bin/env python3
"""Renders a crosscut HTML report in headless Chromium and checks what a reader would see.

  check_report.py --chromium PATH --html FILE --png OUT [--expect ID=SERIES:POINTS ...]

Fails (exit 1, saying why) when the page logged anything to the console, refers to any
resource (a report fetches nothing when viewed), renders blank (the screenshot's luminance
has too little variance), or lacks an expected figure: each --expect names a figure id, the
number of series in it and the number of points in each series ("*" for any).
"""
import argparse
import html.parser
import re
import struct
import subprocess
import sys
import zlib


def png_luminance(path):
    """Luminance values of an 8-bit RGB or RGBA PNG (what Chromium writes)."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, width, height, channels = 8, b"", 0, 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour not in (2, 6):
                raise ValueError(f"{path}: bit depth {depth}, colour type {colour} not handled")
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    previous = bytearray(stride)
    values = []
    for row in range(height):
        start = row * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1:start + 1 + stride])
        for i in range(stride):
            left = line[i - channels] if i >= channels else 0
            up = previous[i]
            corner = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + left) & 255
            elif kind == 2:
                line[i] = (line[i] + up) & 255
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 255
        previous = line
        for x in range(0, stride, channels * 4):  # every fourth pixel is enough
            values.append(0.299 * line[x] + 0.587 * line[x + 1] + 0.114 * line[x + 2])
    return values


class Figures(html.parser.HTMLParser):
    """Each <figure id>'s series (g.series) with their data-points."""

    def __init__(self):
        super().__init__()
        self.figures, self.current, self.depth = {}, None, 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "figure" and "id" in a:
            self.current, self.depth = a["id"], 0
            self.figures[self.current] = []
        if self.current is not None:
            self.depth += 1
            if tag == "g" and "series" in (a.get("class") or "").split():
                self.figures[self.current].append((a.get("data-series"), int(a.get("data-points", "0"))))

    def handle_endtag(self, tag):
        if self.current is not None:
            self.depth -= 1
            if tag == "figure":
                self.current = None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--chromium", required=True)
    parser.add_argument("--html", required=True)
    parser.add_argument("--png", required=True)
    parser.add_argument("--expect", action="append", default=[])
    parser.add_argument("--height", type=int, default=2400)
    args = parser.parse_args()
    problems = []
    text = open(args.html, encoding="utf-8").read()
    for m in re.finditer(r"""\b(src|href)\s*=\s*["']([^"']*)""", text):
        problems.append(f"refers to a resource: {m.group(1)}={m.group(2)}")
    if re.search(r"url\(|@import|<script", text):
        problems.append("has a script, an @import or a url(): a report fetches nothing")
    url = "file://" + __import__("os").path.abspath(args.html)
    common = [args.chromium, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
              "--enable-logging=stderr", "--v=0", "--no-first-run"]
    shot = subprocess.run(common + [f"--window-size=1100,{args.height}", f"--screenshot={args.png}", url],
                          capture_output=True, text=True, timeout=120)
    dom = subprocess.run(common + ["--dump-dom", url], capture_output=True, text=True, timeout=120)
    for out in (shot.stderr, dom.stderr):
        for line in out.splitlines():
            if ":CONSOLE" in line:
                problems.append("console: " + line)
    if shot.returncode != 0 or dom.returncode != 0:
        problems.append(f"chromium exited {shot.returncode} / {dom.returncode}: {shot.stderr[-400:]}")
    else:
        lum = png_luminance(args.png)
        mean = sum(lum) / len(lum)
        sd = (sum((v - mean) ** 2 for v in lum) / len(lum)) ** 0.5
        print(f"check_report: {args.png}: luminance mean {mean:.1f}, sd {sd:.1f} over {len(lum)} pixels")
        if sd < 8.0:
            problems.append(f"the screenshot is blank: luminance sd {sd:.2f} < 8")
        figures = Figures()
        figures.feed(dom.stdout)
        for expect in args.expect:
            fid, shape = expect.split("=")
            count, points = shape.split(":")
            series = figures.figures.get(fid)
            if series is None:
                problems.append(f"figure {fid} is missing (present: {', '.join(sorted(figures.figures))})")
                continue
            if len(series) != int(count):
                problems.append(f"figure {fid} has {len(series)} series, not {count}")
            for name, n in series:
                if points != "*" and n != int(points):
                    problems.append(f"figure {fid}: series {name} has {n} points, not {points}")
            print(f"check_report: {fid}: {len(series)} series, points {[n for _, n in series]}")
    for p in problems:
        print("check_report: " + p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
