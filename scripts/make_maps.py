#!/usr/bin/env python3
"""Writes the MovingAI-format map and scenario of experiments/movingai.toml, the
occupancy image and ROS map_server YAML of experiments/occupancy.toml, and the GeoJSON
footprints of experiments/geojson.toml, from a fixed seed (so the committed files are
reproducible: running this again writes the same bytes).

    python3 scripts/make_maps.py            # writes experiments/maps/

streets.map: a street grid (octile, 64 x 40 cells): blocks of buildings between
streets three cells wide, some blocks split by an alley one cell wide, some cut by a
wall one cell thick. streets.map.scen: 40 problems between free cells, bucketed as
MovingAI does (bucket = floor(optimal / 4)), each with its optimal octile length from
a Dijkstra search here (8-connected, diagonal sqrt(2), no corner cutting: a diagonal
move needs both cells beside it free). The Rust test
crates/runner/tests/runner/maps.rs checks every length with its own search.
"""
import heapq
import json
import struct
import zlib
import math
import pathlib
import random

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "experiments" / "maps"
W, H = 64, 40
STREET, BLOCK = 3, 7


def streets(rng):
    blocked = [[False] * W for _ in range(H)]
    # The map's border is a wall.
    for x in range(W):
        blocked[0][x] = blocked[H - 1][x] = True
    for y in range(H):
        blocked[y][0] = blocked[y][W - 1] = True
    pitch = STREET + BLOCK
    for by in range(STREET + 1, H - 1, pitch):
        for bx in range(STREET + 1, W - 1, pitch):
            h = min(BLOCK, H - 1 - STREET - by)
            w = min(BLOCK, W - 1 - STREET - bx)
            if h <= 0 or w <= 0 or rng.random() < 0.12:  # a square: no building
                continue
            for y in range(by, by + h):
                for x in range(bx, bx + w):
                    blocked[y][x] = True
            kind = rng.random()
            if kind < 0.3:  # an alley one cell wide through the block
                if rng.random() < 0.5:
                    ax = bx + rng.randrange(2, w - 2) if w > 4 else bx + w // 2
                    for y in range(by, by + h):
                        blocked[y][ax] = False
                else:
                    ay = by + rng.randrange(2, h - 2) if h > 4 else by + h // 2
                    for x in range(bx, bx + w):
                        blocked[ay][x] = False
            elif kind < 0.45:  # a courtyard
                for y in range(by + 2, by + h - 2):
                    for x in range(bx + 2, bx + w - 2):
                        blocked[y][x] = False
    # Walls one cell thick across some streets (dead ends a forward sensor must find).
    for _ in range(5):
        if rng.random() < 0.5:
            y = rng.randrange(1, H - 1)
            x0 = rng.randrange(1, W - 8)
            for x in range(x0, x0 + rng.randrange(3, 7)):
                blocked[y][x] = True
        else:
            x = rng.randrange(1, W - 1)
            y0 = rng.randrange(1, H - 8)
            for y in range(y0, y0 + rng.randrange(3, 7)):
                blocked[y][x] = True
    return blocked


def octile_dijkstra(blocked, start):
    """Octile distances from start to every free cell (no corner cutting)."""
    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if d > dist[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if dx == 0 and dy == 0:
                    continue
                nx, ny = x + dx, y + dy
                if not (0 <= nx < W and 0 <= ny < H) or blocked[ny][nx]:
                    continue
                if dx and dy and (blocked[y][nx] or blocked[ny][x]):
                    continue
                nd = d + (math.sqrt(2) if dx and dy else 1.0)
                if nd < dist.get((nx, ny), math.inf):
                    dist[(nx, ny)] = nd
                    heapq.heappush(heap, (nd, (nx, ny)))
    return dist


def scenario(blocked, rng, count=40):
    free = [(x, y) for y in range(H) for x in range(W) if not blocked[y][x]]
    rows = []
    while len(rows) < count:
        s = rng.choice(free)
        dist = octile_dijkstra(blocked, s)
        g = rng.choice(free)
        if g not in dist or dist[g] < 20:  # unreachable (a courtyard) or too short
            continue
        rows.append((int(dist[g] // 4), s, g, dist[g]))
    rows.sort(key=lambda r: (r[0], r[3]))
    lines = ["version 1"]
    for bucket, s, g, d in rows:
        lines.append(f"{bucket}\tstreets.map\t{W}\t{H}\t{s[0]}\t{s[1]}\t{g[0]}\t{g[1]}\t{d:.8f}")
    return "\n".join(lines) + "\n"


def footprints(rng):
    """A few buildings in a local metric frame (a UTM-like offset, so that the
    experiment's `origin` is used): rectangles, an L, a courtyard block with a hole."""
    e0, n0 = 500000.0, 4649000.0
    features = []

    def feature(name, rings):
        closed = [[[round(e0 + x, 3), round(n0 + y, 3)] for x, y in r + r[:1]] for r in rings]
        features.append({"type": "Feature", "properties": {"name": name},
                         "geometry": {"type": "Polygon", "coordinates": closed}})

    for i in range(4):
        x, y = 40.0 + 45.0 * i, rng.uniform(-30.0, -10.0)
        w, h = rng.uniform(15.0, 25.0), rng.uniform(15.0, 30.0)
        feature(f"block {i + 1}", [[(x, y), (x + w, y), (x + w, y + h), (x, y + h)]])
    feature("L building", [[(70.0, 25.0), (100.0, 25.0), (100.0, 35.0), (80.0, 35.0), (80.0, 60.0), (70.0, 60.0)]])
    feature("courtyard block", [[(130.0, 15.0), (170.0, 15.0), (170.0, 55.0), (130.0, 55.0)],
                                [(140.0, 25.0), (140.0, 45.0), (160.0, 45.0), (160.0, 25.0)]])
    return json.dumps({"type": "FeatureCollection", "features": features}, indent=1) + "\n"


def png(pixels):
    """An 8-bit greyscale PNG of rows of values 0-255."""
    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    h, w = len(pixels), len(pixels[0])
    raw = b"".join(b"\x00" + bytes(row) for row in pixels)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def warehouse(rng):
    """A 160 x 100 pixel occupancy image at 1 m per pixel, as map_server writes one:
    254 free, 0 occupied, 205 unknown. Outer walls, two rows of shelves with gaps, a
    loading bay whose far part was never mapped (unknown: blocked for the planners)."""
    w, h = 160, 100
    img = [[254] * w for _ in range(h)]
    for x in range(w):
        img[0][x] = img[h - 1][x] = 0
    for y in range(h):
        img[y][0] = img[y][w - 1] = 0
    for row_y in (30, 62):
        x = 25
        while x < 135:
            length = rng.randrange(12, 24)
            for y in range(row_y, row_y + 6):
                for xx in range(x, min(x + length, 135)):
                    img[y][xx] = 0
            x += length + rng.randrange(6, 12)
    for y in range(75, 99):
        for x in range(140, 159):
            img[y][x] = 205
    yaml = ("image: warehouse.png\nresolution: 1.0\norigin: [-10.0, -5.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return png(img), yaml


def main():
    rng = random.Random(20261221)
    blocked = streets(rng)
    text = f"type octile\nheight {H}\nwidth {W}\nmap\n"
    text += "".join("".join("@" if b else "." for b in row) + "\n" for row in blocked)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "streets.map").write_text(text)
    (OUT / "streets.map.scen").write_text(scenario(blocked, rng))
    (OUT / "buildings.geojson").write_text(footprints(rng))
    image, yaml = warehouse(rng)
    (OUT / "warehouse.png").write_bytes(image)
    (OUT / "warehouse.yaml").write_text(yaml)
    print(f"wrote {OUT}/streets.map, streets.map.scen, buildings.geojson, warehouse.png, warehouse.yaml")


if __name__ == "__main__":
    main()
