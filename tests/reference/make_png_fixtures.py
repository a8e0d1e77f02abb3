#!/usr/bin/env python3
"""PNGs for cacc's PNG reader (include/cacc/image/png_fast.hpp), written by an encoder of their
own (zlib and struct only, every row filter type 0-4 in turn), each with its pixels as raw RGB
(`<name>.rgb`, height x width x 3 bytes, alpha dropped):

  png_rgb_filters.png     8-bit RGB, 37 x 23, rows filtered None, Sub, Up, Average, Paeth in turn,
                          image data split over two IDAT chunks, a tEXt chunk
  png_rgba_filters.png    8-bit RGBA, 41 x 19, the same filters, alpha varying
  png_rgba_gamma.png      as png_rgba_filters but with a gAMA chunk of 1/2.2 (left to libpng)
Run: /usr/bin/python3 make_png_fixtures.py"""
import os
import struct
import zlib

here = os.path.dirname(os.path.abspath(__file__))


def pixels(w, h, channels, seed):
    state = seed
    rows = []
    for y in range(h):
        row = []
        for x in range(w):
            px = []
            for c in range(channels):
                state = (state * 1103515245 + 12345) & 0x7FFFFFFF
                # smooth parts (good for Up/Paeth) and noise, as in a spectrogram
                v = (x * 7 + y * 3 + c * 50) % 256 if (x // 8 + y // 5) % 2 else (state >> 8) & 255
                px.append(v)
            row.append(px)
        rows.append(row)
    return rows


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def filtered(rows, channels):
    out = bytearray()
    prev = [0] * (len(rows[0]) * channels)
    for y, row in enumerate(rows):
        cur = [v for px in row for v in px]
        f = y % 5
        out.append(f)
        for i, v in enumerate(cur):
            a = cur[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][f]
            out.append((v - pred) & 255)
        prev = cur
    return bytes(out)


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def write(name, w, h, channels, seed, extra=b""):
    rows = pixels(w, h, channels, seed)
    data = zlib.compress(filtered(rows, channels), 9)
    half = len(data) // 2
    colour = 6 if channels == 4 else 2
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, colour, 0, 0, 0)) +
           extra + chunk(b"tEXt", b"Software\x00make_png_fixtures.py") +
           chunk(b"IDAT", data[:half]) + chunk(b"IDAT", data[half:]) + chunk(b"IEND", b""))
    with open(os.path.join(here, name + ".png"), "wb") as f:
        f.write(png)
    with open(os.path.join(here, name + ".rgb"), "wb") as f:
        f.write(bytes(v for row in rows for px in row for v in px[:3]))


write("png_rgb_filters", 37, 23, 3, 1)
write("png_rgba_filters", 41, 19, 4, 2)
write("png_rgba_gamma", 41, 19, 4, 2, chunk(b"gAMA", struct.pack(">I", 45455)))
print("wrote png_*.png and .rgb in", here)
