"""The righting-arm curve of a box barge, computed exactly: writes box_barge.toml.

A prismatic barge of rectangular section (breadth B, depth D, draught T upright, centre of
gravity KG above the keel) heeled by φ floats at the waterline that keeps its immersed area
B·T; the immersed part is the section cut by that line (a polygon), its centroid the centre
of buoyancy, and GZ the horizontal distance from G to it. Up to the angle at which the deck
edge immerses or the bilge emerges (the smaller of atan(2(D − T)/B) and atan(2T/B)) this is
the wall-sided formula GZ = sin φ·(GM + ½·BM·tan²φ), BM = B²/(12T) (e.g. Rawson & Tupper,
Basic Ship Theory, 5th ed., §4, "wall-sided formula"), which tests/ships.rs checks the table
against; beyond, the exact section. Run: python3 examples/ships/box_barge.py > examples/ships/box_barge.toml
"""

import math

B, D, T, KG = 10.0, 5.0, 3.0, 3.8  # metres
BM = B * B / (12.0 * T)
GM = T / 2.0 + BM - KG
HEELS = list(range(0, 92, 2))  # degrees


def clipped(polygon, up, level):
    """The part of `polygon` where up·p <= level (Sutherland–Hodgman, one half-plane)."""
    out = []
    for i, p in enumerate(polygon):
        q = polygon[(i + 1) % len(polygon)]
        dp = up[0] * p[0] + up[1] * p[1] - level
        dq = up[0] * q[0] + up[1] * q[1] - level
        if dp <= 0.0:
            out.append(p)
        if (dp < 0.0) != (dq < 0.0) and dp != dq:
            s = dp / (dp - dq)
            out.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
    return out


def area_and_centroid(polygon):
    a = cy = cz = 0.0
    for i, p in enumerate(polygon):
        q = polygon[(i + 1) % len(polygon)]
        cross = p[0] * q[1] - q[0] * p[1]
        a += cross
        cy += (p[0] + q[0]) * cross
        cz += (p[1] + q[1]) * cross
    a *= 0.5
    return a, (cy / (6.0 * a), cz / (6.0 * a))


def gz(phi):
    section = [(-B / 2, 0.0), (B / 2, 0.0), (B / 2, D), (-B / 2, D)]
    up = (-math.sin(phi), math.cos(phi))  # the vertical in the barge's frame: heeled to +y
    corners = [up[0] * y + up[1] * z for y, z in section]
    lo, hi = min(corners), max(corners)
    for _ in range(200):  # the waterline that keeps the displaced area B·T
        level = 0.5 * (lo + hi)
        if area_and_centroid(clipped(section, up, level))[0] < B * T:
            lo = level
        else:
            hi = level
    _, (by, bz) = area_and_centroid(clipped(section, up, 0.5 * (lo + hi)))
    return (by - 0.0) * math.cos(phi) + (bz - KG) * math.sin(phi)


print('name = "box barge, B 10 m, D 5 m, T 3 m, KG 3.8 m"')
print(
    'source = "computed exactly for its rectangular section by examples/ships/box_barge.py '
    '(the wall-sided formula of e.g. Rawson & Tupper, Basic Ship Theory, up to deck-edge '
    'immersion at 21.8°)"'
)
print("[righting]")
print(f"gm = {GM:.4f}")
print(f"heel_deg = [{', '.join(str(h) for h in HEELS)}]")
print(f"gz_m = [{', '.join(f'{gz(math.radians(h)):.4f}' for h in HEELS)}]")
