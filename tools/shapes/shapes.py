"""The shapes, each drawn from ellipses, capsules, limbs (tubes), splines and polygons.

Design space: roughly 100 units across, y up; generate.py rescales and recentres.
Animals face right unless said otherwise. Keep every part at least ~5 units wide
(about 4 % of the final size) so the tiling morph has something to work with.
"""

import math

from geom import C, E, P, S, T, U, arc_pts, bulge, finish, mirror_x, polar, sym, tube
from shapely import affinity
from shapely.geometry import Point, Polygon

SHAPES = {}


def shape(fn):
    SHAPES[fn.__name__.replace("_", "-")] = fn
    return fn


def leg(top, knee, foot, r=(4.5, 3.2, 3.0)):
    return tube([top, knee, foot], list(r))


# ---------------------------------------------------------------- mandatory


@shape
def camel():
    """Bactrian camel standing, two humps, long curved neck."""
    body = E(45, 52, 27, 12)
    humps = [E(33, 62, 11, 11), E(55, 62, 10.5, 10)]
    neck = tube([(66, 54), (78, 51), (86, 60), (89, 72)], [8, 6, 5, 4.5])
    head = [E(94, 74, 8, 4.2, -12), E(87, 77, 4, 4)]
    ear = T((85, 79), (84, 83), 2, 1.5)
    legs = [
        leg((60, 46), (61, 26), (61, 5), (5, 3, 2.8)),
        leg((71, 46), (73, 26), (72, 5), (5, 3, 2.8)),
        leg((22, 46), (21, 27), (22, 5), (6, 3.2, 2.8)),
        leg((33, 46), (35, 27), (33, 5), (6, 3.2, 2.8)),
    ]
    feet = [E(x + 1.5, 4, 4, 2) for x in (61, 72, 22, 33)]
    tail = tube([(19, 56), (14, 48), (14, 40)], [3, 2.6, 2.8])
    return finish(U(body, humps, neck, head, ear, legs, feet, tail))


@shape
def dog():
    """Dog standing, floppy ear, tail up."""
    body = [E(45, 50, 24, 10.5), E(63, 50, 10, 11.5), E(27, 52, 10, 10)]
    neck = tube([(63, 55), (73, 68)], [8.5, 7])
    head = E(77, 72, 8.5, 7.5)
    snout = tube([(80, 70), (92, 67)], [5, 4])
    nose = E(93, 68.5, 2.6, 2.6)
    ear = tube([(73, 78), (69, 71), (68, 64)], [4, 3.4, 3])
    legs = [
        leg((64, 44), (65, 26), (66, 8), (4.5, 3.2, 3)),
        leg((54, 44), (53, 26), (53, 8), (4.5, 3.2, 3)),
        tube([(25, 47), (29, 32), (23, 21), (23, 8)], [6.5, 4.2, 3.2, 3]),
        tube([(35, 47), (39, 32), (34, 21), (35, 8)], [6, 4, 3.2, 3]),
    ]
    paws = [E(x + 2, 6.5, 4.3, 2.6) for x in (66, 53, 23, 35)]
    tail = tube([(21, 56), (14, 64), (12, 75)], [3.2, 2.8, 2.6])
    return finish(U(body, neck, head, snout, nose, ear, legs, paws, tail))


@shape
def swan():
    """Swan afloat, S-curved neck, folded wings."""
    body = S([(5, 62), (10, 50), (22, 37), (48, 28), (74, 29), (88, 37), (84, 47), (66, 52), (44, 58), (24, 60)])
    wing = E(42, 50, 26, 11, 10)
    neck = tube([(76, 42), (86, 54), (85, 67), (76, 78), (74, 88), (80, 93)], [7, 5, 4.3, 4.3, 4.3, 4.5])
    head = E(82, 93, 6, 4.5, -10)
    beak = T((85, 92), (96, 86), 3.2, 1.5)
    return finish(U(body, wing, neck, head, beak))


@shape
def lily():
    """Lily flower on a stem with one leaf, recurved petals and two stamens."""
    centre = tube([(50, 42), (50, 58), (50, 76), (51, 90)], [5, 8, 6.5, 1.5])
    left = tube([(48, 44), (40, 58), (30, 70), (19, 74), (11, 69)], [3.5, 7.5, 7, 5, 2])
    right = mirror_x(left)
    back_l = tube([(49, 46), (44, 62), (38, 78), (34, 84)], [4, 6, 4, 1.5])
    back_r = mirror_x(back_l)
    stamens = [
        tube([(50, 55), (42, 80), (39, 94)], [3, 2.8, 2.8]),
        E(39, 96, 3.8, 3.8),
        tube([(50, 55), (58, 80), (61, 94)], [3, 2.8, 2.8]),
        E(61, 96, 3.8, 3.8),
    ]
    cup = P([(45, 38), (55, 38), (62, 56), (38, 56)])
    stem = tube([(50, 40), (51, 20), (48, 0)], [3, 3, 3])
    leaf = tube([(50, 18), (60, 22), (70, 30), (78, 42)], [2.5, 5, 4.5, 1])
    return finish(U(centre, left, right, back_l, back_r, stamens, cup, stem, leaf))


@shape
def dove():
    """Dove in flight, wings raised, olive twig in its beak."""
    body = S([(24, 46), (40, 39), (62, 39), (78, 45), (84, 52), (78, 58), (60, 57), (40, 53)])
    head = E(82, 56, 7, 6.2)
    beak = T((87, 56), (96, 54), 2.8, 1.8)
    tail = [tube([(30, 50), (5, t)], [5, 4.5]) for t in (39, 48, 57)]
    tail_base = P([(30, 46), (8, 39), (8, 57), (30, 54)])
    near = [tube([(54, 54), (x, y)], [7, 4.6]) for x, y in ((14, 80), (20, 89), (29, 95), (40, 99), (51, 98))]
    near_base = P([(40, 52), (16, 78), (21, 87), (29, 92), (40, 95), (50, 94), (64, 56)])
    far = [tube([(64, 54), (x, y)], [5, 4]) for x, y in ((60, 88), (67, 87), (73, 82))]
    far_base = P([(58, 54), (60, 84), (72, 79), (72, 54)])
    branch = [
        tube([(95, 53), (92, 44), (86, 36)], [2.8, 2.8, 2.8]),
        E(90, 37, 5.5, 3.1, -50),
        E(97, 44, 5, 3, 30),
        E(84, 32, 5, 3, -80),
    ]
    return finish(U(body, head, beak, tail, tail_base, near, near_base, far, far_base, branch))


@shape
def fish():
    """Fish with forked tail, dorsal and belly fins, open mouth."""
    body = S([(16, 50), (30, 63), (55, 69), (80, 62), (95, 51), (80, 40), (55, 31), (30, 37)])
    tail = P([(22, 50), (3, 70), (10, 50), (3, 30)])
    tail = U(tail, E(20, 50, 6, 8))
    dorsal = P([(40, 64), (50, 80), (68, 67)])
    ventral = P([(48, 35), (55, 24), (64, 34)])
    pect = tube([(66, 46), (58, 40)], [3, 2.2])
    mouth = P([(99, 51), (90, 49), (99, 45)])
    return finish(U(body, tail, dorsal, ventral, pect).difference(mouth))


@shape
def bird():
    """Songbird perched on a twig."""
    body = E(47, 52, 24, 15, 20)
    chest = E(58, 56, 12, 13)
    head = E(69, 68, 10, 9.5)
    beak = P([(76, 72), (89, 67), (77, 64)])
    tail = P([(34, 48), (3, 40), (7, 27), (38, 40)])
    # One leg only: two legs on the branch would enclose a hole, and outlines have none.
    legs = [C((53, 40), (53, 28), 3)]
    feet = [E(55, 27, 6, 2.6)]
    branch = [C((26, 24), (90, 24), 3.4), C((78, 24), (86, 33), 2.6)]
    return finish(U(body, chest, head, beak, tail, legs, feet, branch))


@shape
def turtle():
    """Sea turtle seen from above, four flippers."""
    shell = E(50, 50, 25, 30)
    head = E(50, 89, 8, 9.5)
    neck = C((50, 75), (50, 86), 6)
    front = tube([(32, 66), (18, 74), (6, 70)], [7.5, 5.5, 2.8])
    back = tube([(33, 30), (24, 22), (20, 15)], [6, 4.5, 3])
    tail = T((50, 22), (50, 10), 3.5, 2)
    return finish(U(shell, head, neck, sym(U(front, back)), tail))


@shape
def rabbit():
    """Rabbit sitting, long ears up."""
    body = E(40, 30, 24, 20)
    haunch = E(32, 26, 18, 18)
    chest = E(55, 32, 12, 16)
    head = E(65, 52, 12, 10, 15)
    ears = [tube([(60, 58), (56, 76), (50, 93)], [4.5, 5.2, 3.5]), tube([(66, 59), (68, 77), (66, 91)], [4, 4.7, 3])]
    tail = E(15, 33, 6.5, 6.5)
    front = tube([(57, 24), (61, 6)], [4.5, 3.6])
    foot = E(38, 5, 19, 4.5)
    return finish(U(body, haunch, chest, head, ears, tail, front, foot))


@shape
def bat():
    """Bat with spread wings seen from the front, scalloped wing edges."""
    body = E(50, 50, 7, 13)
    head = E(50, 65, 6.5, 6)
    ears = [P([(45, 66), (43, 79), (49.5, 70)]), P([(50.5, 70), (57, 79), (55, 66)])]
    top = [(54, 60), (66, 66), (80, 72), (90, 66), (99, 56)]
    tips = [(99, 56), (91, 38), (77, 32), (62, 34), (54, 40)]
    lower = []
    for a, b in zip(tips, tips[1:]):
        lower += bulge(a, b, -4.5)[1:]
    wing = P(top + lower)
    return finish(U(body, head, ears, wing, mirror_x(wing)))


@shape
def butterfly():
    """Butterfly seen from above, four wings, clubbed antennae."""
    upper = S([(51, 56), (60, 74), (72, 90), (88, 95), (97, 86), (93, 70), (80, 58), (60, 52)])
    lower = S([(52, 48), (70, 48), (84, 40), (86, 26), (76, 14), (64, 14), (56, 26), (52, 38)])
    wings = sym(U(upper, lower))
    body = E(50, 48, 4, 24)
    head = E(50, 73, 4.8, 4.5)
    antenna = U(tube([(48, 76), (44, 86), (40, 94)], [2.6, 2.6, 2.6]), E(40, 95, 4, 4))
    return finish(U(wings, body, head, sym(antenna)))


@shape
def horse():
    """Horse standing, arched neck, mane and flowing tail."""
    body = [E(45, 55, 25, 11.5), E(65, 55, 10, 12), E(26, 57, 11.5, 11.5)]
    neck = tube([(64, 60), (72, 73), (77, 82)], [10, 8, 6.5])
    mane = tube([(60, 67), (68, 81), (74, 89)], [3.2, 3.2, 3])
    head = [tube([(79, 85), (91, 70)], [6, 4.2]), E(81, 81, 5.5, 5)]
    ears = [T((76, 88), (75, 95), 2.4, 1.5), T((79, 88), (79, 95), 2.4, 1.5)]
    legs = [
        leg((66, 48), (67, 29), (68, 8), (4.5, 2.9, 2.7)),
        leg((58, 48), (56, 29), (57, 8), (4.5, 2.9, 2.7)),
        tube([(24, 50), (29, 34), (23, 22), (24, 8)], [6.5, 3.8, 3, 2.7]),
        tube([(34, 50), (38, 34), (33, 22), (34, 8)], [6, 3.6, 3, 2.7]),
    ]
    hooves = [E(x + 0.8, 6, 3.4, 2.4) for x in (68, 57, 24, 34)]
    tail = tube([(18, 62), (11, 54), (9, 40), (12, 28)], [3.5, 4.5, 4.5, 3])
    return finish(U(body, neck, mane, head, ears, legs, hooves, tail))


@shape
def cat():
    """Cat sitting in profile, pointed ears, tail curled on the ground."""
    base = E(40, 12, 22, 9)
    body = E(40, 30, 20, 22)
    chest = E(52, 42, 11, 17)
    head = E(56, 68, 12, 10.5)
    muzzle = E(66, 64, 5, 4.5)
    ears = [P([(46, 72), (47, 90), (56, 78)]), P([(57, 78), (65, 90), (67, 71)])]
    front = tube([(55, 38), (57, 6)], [5, 4])
    paw = E(60, 5, 6, 3.5)
    tail = tube([(22, 10), (10, 10), (5, 22), (9, 35), (15, 40)], [4.5, 4.2, 3.8, 3.4, 3])
    return finish(U(base, body, chest, head, muzzle, ears, front, paw, tail))


@shape
def lizard():
    """Lizard (gecko) seen from above, splayed toes, curling tail."""
    spine = [(50, 86), (49, 76), (46, 64), (48, 52), (53, 40)]
    body = tube(spine, [5, 6, 8, 7, 5.5])
    head = E(51, 90, 6.5, 8.5)
    tail = tube([(53, 40), (54, 28), (49, 17), (40, 11), (32, 14), (30, 21)], [5.5, 4.5, 3.8, 3.2, 2.8, 2.6])

    def foot(at):
        x, y = at
        return U(E(x, y, 3.4), [C((x, y), (x + 4.5 * math.cos(a), y + 4.5 * math.sin(a)), 1.6) for a in (0.5, 1.57, 2.6)])

    fl = U(tube([(45, 68), (36, 70), (31, 78)], [3.4, 3, 2.8]), affinity.rotate(foot((31, 80)), 10, (31, 80)))
    fr = U(tube([(49, 70), (58, 70), (64, 78)], [3.4, 3, 2.8]), affinity.rotate(foot((64, 80)), -10, (64, 80)))
    bl = U(tube([(49, 46), (38, 44), (34, 36)], [3.6, 3.2, 2.8]), affinity.rotate(foot((33, 34)), 180, (33, 34)))
    br = U(tube([(52, 44), (62, 46), (67, 38)], [3.6, 3.2, 2.8]), affinity.rotate(foot((68, 36)), 180, (68, 36)))
    return finish(U(body, head, tail, fl, fr, bl, br))


@shape
def leaf():
    """Leaf with a stalk, tilted."""
    blade = tube([(50, 22), (46, 40), (47, 60), (54, 80), (64, 94)], [1.5, 15, 17, 11, 1.2], per_seg=20)
    teeth = []
    stem = tube([(50, 24), (50, 12), (46, 2)], [2.8, 2.8, 2.8])
    return finish(affinity.rotate(U(blade, teeth, stem), -25, (50, 50)))


@shape
def hand():
    """Open hand, fingers slightly spread, thumb out."""
    palm = P([(32, 22), (66, 22), (70, 58), (30, 60)]).buffer(6)
    fingers = [
        C((37, 58), (30, 88), 5.2),
        C((48, 62), (47, 97), 5.4),
        C((59, 60), (64, 92), 5.2),
        C((67, 54), (78, 78), 4.6),
    ]
    thumb = tube([(32, 34), (20, 46), (12, 58)], [8, 6, 5.4])
    wrist = P([(36, 0), (62, 0), (64, 24), (34, 24)])
    return finish(U(palm, fingers, thumb, wrist))
