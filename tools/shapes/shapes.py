"""The shapes, each drawn from ellipses, capsules, limbs (tubes), splines and polygons.

Design space: roughly 100 units across, y up; generate.py rescales and recentres.
Animals face right unless said otherwise. Keep every part at least ~5 units wide
(about 4 % of the final size) so the tiling morph has something to work with.
"""

import math

from geom import C, E, P, S, T, U, arc_pts, bulge, finish, mirror_x, polar, spline, sym, tube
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
    body = [E(45, 50, 24, 11), E(62, 50, 10.5, 12.5), E(27, 52, 10, 10)]
    neck = tube([(62, 56), (71, 66)], [9, 7.5])
    head = E(76, 70, 9, 8)
    snout = tube([(80, 68), (92, 65)], [5.6, 4.6])
    nose = E(93, 67, 2.8, 2.8)
    ear = tube([(72, 77), (68, 69), (67, 61)], [4.5, 4, 3.5])
    legs = [
        leg((64, 44), (65, 26), (66, 8), (4.8, 3.4, 3.2)),
        leg((54, 44), (53, 26), (53, 8), (4.8, 3.4, 3.2)),
        tube([(25, 47), (29, 32), (23, 21), (23, 8)], [6.5, 4.4, 3.4, 3.2]),
        tube([(35, 47), (39, 32), (34, 21), (35, 8)], [6, 4.2, 3.4, 3.2]),
    ]
    paws = [E(x + 2, 6.5, 4.5, 2.7) for x in (66, 53, 23, 35)]
    tail = tube([(21, 56), (14, 64), (12, 75)], [3.2, 2.9, 2.7])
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
    """Lily flower on a stem with one leaf, recurved petals and long stamens."""
    centre = tube([(50, 42), (50, 58), (50, 74), (52, 86), (55, 88)], [5, 8, 6.5, 3, 1.5])
    left = tube([(48, 44), (40, 58), (30, 70), (18, 74), (10, 70), (8, 63)], [3.5, 7.5, 7, 5, 3, 1.5])
    right = mirror_x(left)
    back_l = tube([(49, 46), (44, 62), (38, 78), (33, 84), (29, 82)], [4, 6, 4, 2.5, 1.2])
    back_r = mirror_x(back_l)
    stamens = [
        tube([(50, 55), (40, 80), (34, 96)], [3, 2.8, 2.8]),
        E(33.5, 97.5, 4.2),
        tube([(50, 55), (60, 80), (66, 96)], [3, 2.8, 2.8]),
        E(66.5, 97.5, 4.2),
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
    front = tube([(58, 24), (63, 6)], [4.5, 3.6])
    foot = E(37, 5, 17, 4.5)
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
    body = E(50, 48, 5.5, 24)
    head = E(50, 73, 5.5, 5)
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
    """Leaf with a serrated edge, pointed tip and a short stalk."""
    side_r, side_l = [], []
    n = 80
    for i in range(n + 1):
        t = i / n
        mx, my = 50 + 6 * math.sin(math.pi * t) * 0.6, 22 + 74 * t  # gently curved midrib
        w = 24 * math.sin(math.pi * t ** 0.75) ** 0.9
        tooth = 1.6 * (1 - abs(((t * 11) % 1) - 0.5) * 2) * (0.2 < t < 0.95)
        side_r.append((mx + w + tooth, my))
        side_l.append((mx - w - tooth, my))
    blade = P(side_r + side_l[::-1])
    stalk = tube([(50, 24), (50, 12), (47, 2)], [2.9, 2.8, 2.8])
    return finish(affinity.rotate(U(blade, stalk), -30, (50, 50)), open_=0.5)


@shape
def hand():
    """Open hand, fingers slightly spread, thumb out."""
    palm = P([(37, 26), (61, 26), (70, 58), (30, 60)]).buffer(6)
    fingers = [
        C((37, 58), (30, 88), 5.2),
        C((48, 62), (47, 97), 5.4),
        C((59, 60), (64, 92), 5.2),
        C((67, 54), (78, 78), 4.6),
    ]
    thumb = tube([(32, 34), (20, 46), (12, 58)], [8, 6, 5.4])
    wrist = P([(34, 0), (64, 0), (67, 28), (31, 28)])
    return finish(U(palm, fingers, thumb, wrist))


# ---------------------------------------------------------------- more animals


@shape
def elephant():
    """African elephant standing: big fan ear, tusk, trunk hanging and curling."""
    body = [E(40, 52, 27, 18), E(23, 53, 14, 15), E(56, 56, 14, 17)]
    head = E(72, 64, 13, 14)
    ear = S([(58, 84), (68, 83), (73, 72), (71, 52), (64, 38), (56, 40), (52, 56), (52, 74)])
    trunk = tube([(80, 60), (86, 46), (87, 30), (89, 18), (94, 13), (97, 18)], [8, 6.5, 5.2, 4.4, 3.6, 3])
    tusk = tube([(78, 50), (86, 45), (92, 47)], [3.2, 2.8, 2.5])
    legs = [tube([(x, 40), (x, 6)], [6.8, 6.2]) for x in (12, 28, 53, 69)]
    feet = [E(x, 6, 7, 3) for x in (12, 28, 53, 69)]
    tail = U(tube([(10, 56), (5, 46), (5, 37)], [2.8, 2.6, 2.6]), E(5, 35, 3.2, 4))
    return finish(U(body, head, ear, trunk, tusk, legs, feet, tail))


@shape
def giraffe():
    """Giraffe standing, long neck, ossicones, long legs."""
    body = [E(35, 52, 20, 11, 12), E(48, 56, 9, 11)]
    neck = tube([(48, 58), (58, 76), (66, 94)], [8, 6, 5])
    mane = tube([(44, 62), (54, 80), (62, 96)], [3, 3, 3])
    head = tube([(66, 98), (80, 93)], [5.2, 3.6])
    horns = [tube([(64, 101), (63, 108)], [2.6, 2.6]), E(63, 109, 3.2, 3.2), tube([(68, 101), (69, 107)], [2.6, 2.6]), E(69, 108, 3, 3)]
    ear = T((62, 100), (56, 104), 2.6, 1.8)
    legs = [
        leg((20, 48), (19, 25), (19, 3), (5, 3, 2.8)),
        leg((30, 46), (32, 25), (31, 3), (5, 3, 2.8)),
        leg((45, 50), (45, 25), (46, 3), (5, 3, 2.8)),
        leg((54, 50), (56, 25), (56, 3), (5, 3, 2.8)),
    ]
    tail = U(tube([(16, 52), (10, 46), (8, 40)], [2.8, 2.7, 2.7]), E(8, 38, 3.2, 4))
    return finish(U(body, neck, mane, head, horns, ear, legs, tail))


@shape
def owl():
    """Owl perched on a branch, ear tufts, wing tips and tail below the branch."""
    body = S([(50, 74), (70, 72), (76, 56), (74, 36), (64, 20), (50, 16), (36, 20), (26, 36), (24, 56), (30, 72)])
    head = P([(28, 60), (27, 80)] + bulge((30, 86), (70, 86), -6) + [(73, 80), (72, 60)]).buffer(2)
    tufts = [tube([(33, 82), (28, 90), (22, 96)], [5.5, 4, 2.8]), tube([(67, 82), (72, 90), (78, 96)], [5.5, 4, 2.8])]
    wings = [tube([(26, 56), (28, 34), (38, 14), (44, 6)], [5, 6, 4.5, 2.6]),
             tube([(74, 56), (72, 34), (62, 14), (56, 6)], [5, 6, 4.5, 2.6])]
    branch = C((4, 20), (96, 20), 4)
    talons = [E(42, 23, 5, 3.5), E(58, 23, 5, 3.5)]
    return finish(U(body, head, tufts, wings, branch, talons))


@shape
def frog():
    """Frog seen from above, bulging eyes, bent hind legs, spread toes."""
    body = E(50, 48, 18, 22)
    head = E(50, 70, 16, 12)
    eyes = [E(40, 79, 5.5, 5), E(60, 79, 5.5, 5)]

    def toes(x, y, angles, length=6):
        return U([tube([(x, y), (x + length * math.cos(a), y + length * math.sin(a))], [2.4, 2.2]) for a in angles]
                 + [E(x + (length + 1) * math.cos(a), y + (length + 1) * math.sin(a), 2.6) for a in angles])

    front = U(tube([(38, 62), (28, 64), (24, 74)], [4, 3.5, 3]), toes(24, 75, (1.2, 1.9, 2.6)))
    hind = U(tube([(38, 36), (20, 40), (14, 28), (24, 16), (18, 8)], [6.5, 5, 4, 3.5, 3]),
             toes(17, 7, (3.3, 4.0, 4.7), 7))
    return finish(U(body, head, eyes, sym(U(front, hind))))


@shape
def snail():
    """Snail crawling right, spiral shell, two eye stalks."""
    # One turn of a spiral, so the silhouette shows the step where the outer whorl ends.
    cx, cy, R = 42, 44, 27
    pts = []
    for i in range(121):
        th = math.radians(70 - 360 * i / 120)
        pts.append((cx + R * (1 - 0.3 * i / 120) * math.cos(th), cy + R * (1 - 0.3 * i / 120) * math.sin(th)))
    shell = P(pts)
    foot = tube([(6, 16), (30, 15), (60, 15), (78, 18), (86, 28), (88, 38)], [3, 6, 7, 7, 7, 6.5])
    stalks = [tube([(88, 40), (93, 58)], [3, 2.8]), E(93.5, 59, 3.8), tube([(84, 40), (80, 55)], [3, 2.8]), E(79.5, 56, 3.8)]
    return finish(U(shell, foot, stalks))


@shape
def seahorse():
    """Seahorse upright facing right, snout, coronet, curled tail."""
    spine = [(44, 84), (41, 76), (44, 66), (48, 54), (46, 41), (41, 31), (42, 21), (50, 14), (58, 16), (58, 24), (52, 25)]
    body = tube(spine, [8, 7, 9, 11, 10, 7.5, 5.5, 4.5, 3.8, 3.2, 2.8])
    belly = E(53, 50, 10, 15, 5)
    head = E(48, 86, 9, 7.5, -15)
    snout = U(tube([(54, 85), (68, 81)], [3.8, 3.2]), E(68, 81, 3.2, 4))
    crown = T((43, 91), (41, 98), 4, 3)
    fin = E(35, 54, 5, 8, -25)
    return finish(U(body, belly, head, snout, crown, fin))


@shape
def whale():
    """Whale with a blunt head, raised tail flukes and a water spout."""
    body = tube([(88, 38), (70, 42), (48, 40), (28, 44), (16, 54), (12, 62)], [16, 18, 15, 9, 5, 4])
    head = E(80, 38, 16, 15)
    flukes = [tube([(12, 62), (2, 70), (0, 76)], [4, 3.5, 2.5]), tube([(12, 62), (16, 74), (22, 78)], [4, 3.5, 2.5])]
    flipper = tube([(64, 28), (56, 18), (50, 16)], [5, 3.5, 2.8])
    spout = [tube([(76, 54), (76, 66)], [3, 2.8]), tube([(76, 66), (70, 72), (64, 70)], [2.8, 2.8, 2.8]),
             tube([(76, 66), (82, 72), (88, 70)], [2.8, 2.8, 2.8])]
    mouth = P([(97, 32), (84, 30), (97, 28)])
    return finish(U(body, head, flukes, flipper, spout).difference(mouth))


@shape
def dolphin():
    """Dolphin leaping in an arc, beak, dorsal fin, flukes."""
    spine = [(12, 24), (22, 40), (38, 56), (58, 62), (76, 55), (88, 43), (96, 34)]
    body = tube(spine, [2.8, 5.5, 9.5, 11, 9.5, 5.5, 2.8])
    flukes = [T((13, 26), (2, 30), 3.2, 2), T((13, 26), (12, 12), 3.2, 2)]
    dorsal = P([(50, 70), (40, 84), (44, 78), (62, 70)]).buffer(1)
    dorsal = U(dorsal, S([(48, 66), (44, 80), (41, 86), (50, 78), (60, 68)]))
    flipper = tube([(70, 50), (66, 38), (62, 34)], [4, 3, 2.5])
    return finish(U(body, flukes, dorsal, flipper))


@shape
def shark():
    """Shark swimming right, tall dorsal fin, crescent tail."""
    body = S([(99, 46), (88, 56), (62, 61), (36, 57), (20, 52), (12, 50), (20, 47), (36, 42), (62, 37), (86, 38)])
    dorsal = S([(46, 58), (54, 72), (58, 84), (62, 78), (64, 68), (70, 58)], per_seg=10)
    tail = [P([(18, 52), (2, 80), (8, 80), (26, 52)]), P([(18, 49), (6, 28), (26, 47)])]
    pect = P([(66, 41), (54, 20), (60, 22), (76, 40)])
    pelvic = P([(36, 44), (30, 36), (42, 43)]).buffer(0.8)
    second = P([(26, 53), (24, 60), (32, 55)]).buffer(0.8)
    return finish(U(body, dorsal, tail, pect, pelvic, second))


@shape
def crab():
    """Crab seen from above, two big pincers, three legs a side."""
    shell = E(50, 46, 25, 16)
    arm = tube([(32, 54), (22, 62), (18, 72)], [4.5, 4, 4])
    claw = E(18, 80, 8, 10, 15).difference(P([(14, 84), (17, 93), (26, 96), (20, 82)]))
    legs = [
        tube([(30, 48), (14, 56), (5, 48)], [3.2, 3, 2.7]),
        tube([(29, 42), (12, 38), (6, 26)], [3.2, 3, 2.7]),
        tube([(33, 36), (24, 24), (20, 11)], [3.2, 3, 2.7]),
    ]
    eyes = [tube([(44, 60), (42, 67)], [2.6, 2.6]), E(42, 68, 3.2)]
    return finish(U(shell, sym(U(arm, claw, legs, eyes))))


@shape
def duck():
    """Duck swimming right, flat bill, upturned tail."""
    body = S([(6, 56), (12, 42), (26, 30), (52, 26), (74, 29), (84, 38), (78, 48), (56, 52), (32, 52), (16, 54)])
    head = E(72, 66, 11, 10)
    neck = C((70, 48), (71, 60), 8)
    bill = E(86, 63, 9.5, 3.6, -8)
    wing = E(44, 44, 22, 9, 8)
    return finish(U(body, head, neck, bill, wing))


@shape
def penguin():
    """Penguin standing, facing right, flipper out, beak."""
    body = E(48, 46, 20, 34, -4)
    head = E(52, 81, 13, 12)
    beak = T((62, 81), (75, 77), 3.2, 1.6)
    flipper = tube([(38, 62), (30, 46), (28, 34)], [6, 4.5, 3])
    feet = E(56, 10, 13, 4)
    tail = T((36, 18), (28, 10), 5, 2.5)
    return finish(U(body, head, beak, flipper, feet, tail))


@shape
def squirrel():
    """Squirrel sitting up, holding a nut, big bushy tail curled up behind."""
    body = E(58, 36, 13, 19, -15)
    haunch = E(54, 22, 14, 13)
    head = E(70, 60, 9.5, 8.5, 10)
    ear = T((66, 66), (64, 76), 3.2, 2.2)
    paws = [tube([(66, 46), (73, 46)], [3.2, 3]), E(76, 46, 4.2, 4.6)]
    foot = E(60, 8, 15, 4)
    tail = tube([(44, 14), (30, 22), (22, 40), (26, 60), (34, 76), (32, 90), (20, 93)], [6, 10, 13, 13, 11, 9, 6])
    return finish(U(body, haunch, head, ear, paws, foot, tail))


@shape
def fox():
    """Fox standing, pointed ears and snout, long bushy tail."""
    body = [E(46, 50, 22, 9.5), E(63, 51, 8.5, 10.5), E(28, 51, 9, 9)]
    neck = tube([(62, 56), (71, 65)], [7.5, 6.5])
    head = S([(68, 59), (69, 70), (75, 73), (85, 68), (95, 62), (84, 58), (74, 56)], per_seg=10)
    ears = [P([(68, 68), (69, 84), (76, 72)]).buffer(0.8), P([(73, 71), (78, 84), (80, 69)]).buffer(0.8)]
    legs = [
        leg((63, 45), (64, 26), (65, 8), (4, 2.9, 2.8)),
        leg((55, 45), (54, 26), (54, 8), (4, 2.9, 2.8)),
        tube([(27, 46), (31, 32), (26, 21), (26, 8)], [5.5, 3.8, 3, 2.8]),
        tube([(36, 46), (40, 32), (35, 21), (36, 8)], [5, 3.6, 3, 2.8]),
    ]
    paws = [E(x + 1.5, 6.5, 3.6, 2.4) for x in (65, 54, 26, 36)]
    tail = tube([(22, 53), (13, 48), (6, 40), (2, 30)], [4, 7, 7.5, 3])
    return finish(U(body, neck, head, ears, legs, paws, tail))


@shape
def deer():
    """Stag standing, branched antlers, short upturned tail."""
    body = [E(44, 52, 22, 10), E(62, 53, 9, 11), E(27, 53, 9.5, 9.5)]
    neck = tube([(62, 57), (70, 74)], [7.5, 5.5])
    head = tube([(71, 77), (84, 71)], [5.2, 3.2])
    ear = T((67, 80), (60, 84), 2.8, 2)
    beam = tube([(71, 81), (67, 92), (60, 100), (52, 104)], [2.9, 2.8, 2.8, 2.7])
    tines = [tube([(68, 89), (75, 98)], [2.8, 2.7]), tube([(63, 97), (66, 106)], [2.8, 2.7]),
             tube([(73, 80), (80, 84)], [2.8, 2.7])]
    legs = [
        leg((63, 46), (64, 26), (65, 4), (4.2, 2.8, 2.7)),
        leg((55, 46), (54, 26), (54, 4), (4.2, 2.8, 2.7)),
        tube([(25, 47), (30, 30), (24, 18), (25, 4)], [5.5, 3.5, 2.8, 2.7]),
        tube([(35, 47), (39, 30), (34, 18), (35, 4)], [5, 3.4, 2.8, 2.7]),
    ]
    tail = E(19, 59, 3.2, 4.5, 30)
    return finish(U(body, neck, head, ear, beam, tines, legs, tail))


@shape
def kangaroo():
    """Kangaroo upright, long ears, small arms, big feet, thick tail."""
    body = E(48, 50, 13, 21, -28)
    haunch = E(42, 34, 15, 13)
    neck = tube([(54, 64), (61, 78)], [7.5, 5.5])
    head = E(63, 82, 7, 6)
    snout = tube([(66, 80), (76, 77)], [4, 2.8])
    ears = [T((60, 86), (57, 97), 3.2, 2.2), T((64, 87), (64, 97), 3, 2)]
    arms = tube([(58, 62), (66, 56), (70, 52)], [3, 2.8, 2.7])
    foot = tube([(40, 26), (46, 8), (64, 5)], [6, 4, 3])
    tail = tube([(32, 30), (18, 16), (4, 8)], [7, 5, 3])
    return finish(U(body, haunch, neck, head, snout, ears, arms, foot, tail))


@shape
def pig():
    """Pig standing, round body, snout, floppy ear, short legs, curly tail."""
    body = E(46, 48, 31, 21)
    head = E(78, 50, 13, 13)
    snout = P([(86, 41), (97, 42), (97, 54), (86, 55)]).buffer(2.5)
    ear = P([(68, 60), (78, 67), (91, 60)]).buffer(1.5)
    legs = [C((x, 34), (x, 15), 5.2) for x in (22, 36, 58, 72)]
    tail = tube([(16, 54), (9, 58), (7, 66), (12, 70), (15, 65)], [2.8, 2.8, 2.8, 2.8, 2.8])
    return finish(U(body, head, snout, ear, legs, tail))


@shape
def sheep():
    """Woolly sheep standing, dark head held forward, thin legs."""
    core = E(44, 54, 27, 15)
    wool = [E(44 + 27 * math.cos(a), 54 + 15 * math.sin(a), 6.5) for a in [i * math.pi / 8 for i in range(16)]]
    neck = tube([(66, 60), (78, 66)], [8, 6])
    head = tube([(80, 68), (92, 56)], [6.5, 4])
    ear = E(76, 73, 5.5, 2.6, 25)
    legs = [C((x, 44), (x, 6), 3) for x in (22, 33, 55, 65)]
    tail = E(14, 58, 5, 6)
    return finish(U(core, wool, neck, head, ear, legs, tail))


@shape
def mouse():
    """Mouse facing right, round ear, pointed nose, long curved tail."""
    body = U(E(44, 32, 25, 16), tube([(55, 32), (82, 28)], [14, 3]))
    ear = E(62, 49, 7.5, 8.5)
    feet = [E(60, 17, 5.5, 2.6), E(36, 17, 7, 3)]
    tail = tube([(21, 30), (10, 25), (4, 36), (8, 50), (20, 58)], [3.2, 3, 2.9, 2.8, 2.7])
    return finish(U(body, ear, feet, tail))


@shape
def eagle():
    """Eagle soaring, seen from below: broad wings, fingered tips, fan tail."""
    body = E(50, 50, 7.5, 18)
    head = U(E(50, 70, 6, 7.5), T((50, 74), (50, 80), 3.5, 1.8))
    wing = S([(54, 62), (68, 68), (82, 70), (90, 66), (90, 46), (78, 42), (66, 39), (55, 38)], per_seg=10)
    fingers = []
    for i in range(4):
        a = math.radians(30 - 17 * i)
        base = (87, 64 - 5 * i)
        fingers.append(T(base, (base[0] + 14 * math.cos(a), base[1] + 14 * math.sin(a)), 3.6, 2.7))
    tail = S([(45, 36), (40, 22), (38, 12), (50, 10), (62, 12), (60, 22), (55, 36)], per_seg=10)
    return finish(U(body, head, sym(U(wing, fingers)), tail))


@shape
def parrot():
    """Parrot perched on a branch, big head, hooked beak, long tail."""
    body = E(48, 60, 15, 21, -18)
    head = E(57, 82, 12, 11.5)
    beak = U(tube([(64, 88), (72, 88), (77, 82), (76, 74), (72, 70)], [5, 5, 4.2, 3.2, 2.4]), E(69, 81, 6, 6.5), E(66, 76, 5, 4))
    wing = E(43, 55, 10, 20, -18)
    tail = tube([(40, 42), (34, 22), (30, 3)], [8, 5.5, 3.4])
    branch = C((20, 40), (82, 40), 3.6)
    feet = [E(52, 44, 4, 3), E(59, 44, 4, 3)]
    return finish(U(body, head, beak, wing, tail, branch, feet))


@shape
def rooster():
    """Rooster standing, comb, wattle, arched tail feathers."""
    body = E(48, 50, 20, 15)
    neck = tube([(60, 56), (66, 72)], [9, 7])
    head = E(68, 76, 7, 6)
    comb = [E(62, 83, 3.8, 4.5), E(67, 85, 3.8, 4.5), E(72, 83, 3.5, 4)]
    beak = T((74, 77), (82, 74), 2.8, 1.6)
    wattle = E(72, 69, 3, 4)
    tail = [
        tube([(32, 56), (24, 74), (14, 82), (6, 74)], [5, 5, 4, 3]),
        tube([(32, 54), (18, 64), (8, 60), (5, 50)], [5, 4.5, 3.6, 3]),
        tube([(32, 50), (20, 48), (12, 38)], [5, 4, 3]),
    ]
    legs = [tube([(44, 38), (42, 14)], [3.6, 2.8]), tube([(56, 38), (60, 14)], [3.6, 2.8])]
    feet = [tube([(34, 11), (44, 11)], [2.8, 2.8]), tube([(58, 11), (68, 11)], [2.8, 2.8])]
    return finish(U(body, neck, head, comb, beak, wattle, tail, legs, feet))


@shape
def dinosaur():
    """Long-necked sauropod dinosaur walking right, long tail."""
    body = [E(45, 44, 24, 15), E(58, 48, 12, 13)]
    neck = tube([(62, 50), (74, 64), (82, 80), (86, 89)], [9, 6.5, 5, 4.6])
    head = E(90, 90, 6.5, 4.2, -10)
    tail = tube([(25, 46), (12, 38), (4, 28), (1, 18)], [9, 6, 4, 2.8])
    legs = [C((x, 36), (x, 6), 5.5) for x in (25, 40, 54, 69)]
    feet = [E(x + 1, 5, 6.3, 2.6) for x in (25, 40, 54, 69)]
    return finish(U(body, neck, head, tail, legs, feet))


@shape
def bear():
    """Bear walking right, shoulder hump, head held low, round ear, thick legs."""
    body = [E(46, 50, 30, 17), E(60, 60, 15, 13), E(24, 54, 13, 13)]
    neck = tube([(70, 58), (82, 52)], [10, 8.5])
    head = E(84, 52, 10, 8.5)
    snout = tube([(88, 50), (99, 46)], [5.5, 3.8])
    ear = E(80, 62, 3.8)
    legs = [tube([(24, 46), (18, 28), (13, 13)], [9, 7, 6]), tube([(34, 42), (38, 28), (41, 13)], [7, 6, 5.5]),
            tube([(64, 46), (70, 29), (74, 13)], [8.5, 6.8, 6]), tube([(56, 42), (54, 28), (51, 13)], [7, 6, 5.5])]
    paws = [E(x + 2, 12, 7, 3) for x in (13, 41, 74, 51)]
    tail = E(11, 58, 4, 3.5)
    return finish(U(body, neck, head, snout, ear, legs, paws, tail))


@shape
def octopus():
    """Octopus: round mantle and six curling arms spread below."""
    mantle = E(50, 70, 20, 24)
    skirt = E(50, 48, 22, 10)
    arms = []
    for side in (1, -1):
        for k, (dx, dy, curl) in enumerate(((6, -40, 6), (20, -34, 8), (34, -20, 8))):
            x0 = 50 + side * (4 + 7 * k)
            pts = [(x0, 48), (50 + side * (dx * 0.7 + 6), 48 + dy * 0.55), (50 + side * (dx + 8), 48 + dy),
                   (50 + side * (dx + 8 + curl), 48 + dy + curl * 0.6)]
            arms.append(tube(pts, [6, 4.6, 3.4, 2.8]))
    return finish(U(mantle, skirt, arms))

# ---------------------------------------------------------------- plants and objects


@shape
def tree():
    """Broad-leaved tree, round bumpy crown, trunk with root flare."""
    trunk = P([(38, 0), (62, 0), (56, 8), (55, 40), (45, 40), (44, 8)])
    branches = [tube([(50, 32), (38, 48)], [4, 3]), tube([(52, 36), (64, 50)], [4, 3])]
    crown = [E(50, 62, 22), E(30, 55, 15), E(70, 55, 15), E(38, 78, 15), E(62, 78, 15), E(50, 88, 12), E(22, 68, 10),
             E(78, 68, 10)]
    return finish(U(trunk, branches, crown))


@shape
def maple_leaf():
    """Maple leaf, five lobes with teeth, short stalk."""
    half = [(0, 50), (9, 31), (17, 37), (26, 21), (39, 37), (47, 33), (60, 48), (73, 30), (80, 33), (95, 16),
            (114, 27), (133, 14), (160, 9)]
    pairs = half + [(-a, r) for a, r in reversed(half[1:])]
    blade = polar((50, 50), pairs)
    stalk = tube([(50, 44), (50, 30), (52, 20)], [2.8, 2.8, 2.8])
    return finish(U(blade, stalk), open_=0.6)


@shape
def key():
    """Old key: trefoil bow, shaft and toothed bit."""
    bow = [E(22, 50, 12), E(14, 60, 9), E(14, 40, 9), E(6, 50, 8)]
    shaft = P([(30, 46), (92, 46), (92, 54), (30, 54)])
    collar = P([(34, 43), (38, 43), (38, 57), (34, 57)]).buffer(1)
    bit = P([(74, 46), (74, 30), (78, 30), (78, 36), (82, 36), (82, 30), (90, 30), (90, 40), (92, 40), (92, 46)])
    return finish(U(bow, shaft, collar, bit))


@shape
def teapot():
    """Teapot with lid and knob, spout, open loop handle."""
    body = E(50, 38, 28, 22).intersection(P([(0, 19), (100, 19), (100, 100), (0, 100)]))
    base = P([(30, 14), (70, 14), (66, 21), (34, 21)]).buffer(1.5)
    lid = E(50, 60, 15, 5)
    knob = E(50, 68, 4.5, 4.5)
    spout = tube([(74, 32), (84, 42), (92, 56), (97, 60)], [7, 4.5, 3.5, 3.5])
    # The handle's lower end stops short of the body: a closed loop would be a hole, and outlines have none.
    handle = tube([(26, 52), (14, 56), (6, 46), (8, 34), (15, 27)], [3.8, 3.8, 3.8, 3.8, 3.6])
    return finish(U(body, base, lid, knob, spout, handle))


@shape
def anchor():
    """Ship's anchor: ring, stock, shank, curved arms with flukes."""
    shank = C((50, 14), (50, 84), 4.2)
    ring = E(50, 91, 7)
    stock = C((34, 80), (66, 80), 3.6)
    arms = tube(arc_pts(50, 44, 32, 198, 342, 16), 4.2)
    tip = arc_pts(50, 44, 32, 198, 198, 1)[0]
    fluke = P([(tip[0] - 8, tip[1] - 2), (tip[0] + 1, tip[1] + 14), (tip[0] + 8, tip[1] - 4)]).buffer(1.2)
    crown = E(50, 13, 6, 5)
    return finish(U(shank, ring, stock, arms, sym(fluke), crown))


@shape
def guitar():
    """Acoustic guitar, figure-of-eight body, neck and headstock, tilted."""
    body = [E(50, 28, 22, 21), E(50, 58, 16.5, 16)]
    neck = C((50, 70), (50, 104), 4)
    head = P([(44, 102), (56, 102), (57, 118), (43, 118)]).buffer(1.5)
    pegs = [C((41, y), (59, y), 2.4) for y in (108, 114)]
    bridge = P([(40, 22), (60, 22), (60, 26), (40, 26)])
    return finish(affinity.rotate(U(body, neck, head, pegs, bridge), -35, (50, 60)))


@shape
def boot():
    """Cowboy boot: notched top, pointed toe, underslung heel."""
    sole = [(31, 0), (45, 0), (46, 9), (52, 6), (95, 6)]
    front = spline([(99, 10), (90, 16), (76, 23), (64, 32), (60, 48), (59, 72), (60, 100)], per_seg=8)
    top = [(53, 100), (44, 91), (35, 100)]
    back = spline([(27, 100), (25, 70), (27, 40), (29, 16), (30, 6)], per_seg=8)
    return finish(P(sole + front + top + back))


@shape
def mushroom():
    """Mushroom: domed cap with down-turned rim, stem with a bulb."""
    cap = S([(5, 46), (10, 64), (28, 80), (50, 85), (72, 80), (90, 64), (95, 46), (88, 44), (70, 50), (50, 52), (30, 50), (12, 44)])
    stem = S([(42, 52), (40, 30), (37, 14), (42, 4), (58, 4), (63, 14), (60, 30), (58, 52)])
    return finish(U(cap, stem))


@shape
def cactus():
    """Saguaro cactus with two raised arms."""
    trunk = C((50, 6), (50, 88), 9)
    left = tube([(44, 38), (30, 38), (24, 46), (24, 66)], [6.5, 6.5, 6.5, 6.5])
    right = tube([(56, 52), (70, 52), (75, 60), (75, 76)], [6, 6, 6, 6])
    ground = P([(34, 0), (66, 0), (62, 8), (38, 8)])
    return finish(U(trunk, left, right, ground))


@shape
def bell():
    """Bell with a top loop and the clapper showing below the rim."""
    right = [(50, 86), (60, 84), (66, 76), (68, 60), (70, 40), (76, 26), (86, 18), (88, 14)]
    left = [(100 - x, y) for x, y in reversed(right[1:])]
    shell = Polygon(spline(right, per_seg=8) + [(12, 14)] + spline(left, per_seg=8)).buffer(0)
    lip = C((12, 14), (88, 14), 2.5)
    loop = E(50, 91, 6.5)
    clapper = E(50, 8, 7.5)
    return finish(U(shell, lip, loop, clapper))


@shape
def rocket():
    """Rocket standing upright: pointed nose, body, three fins, nozzle."""
    right = [(50, 100), (58, 90), (62, 72), (62, 30)]
    nose = P(spline(right, per_seg=8) + [(38, 30)] + [(100 - x, y) for x, y in reversed(spline(right, per_seg=8)[:-1])])
    fins = [P([(40, 40), (24, 18), (24, 6), (40, 22)]).buffer(1), P([(60, 40), (76, 18), (76, 6), (60, 22)]).buffer(1),
            P([(48, 30), (52, 30), (52, 8), (48, 8)]).buffer(1)]
    nozzle = P([(43, 24), (57, 24), (60, 12), (40, 12)])
    return finish(U(nose, fins, nozzle))


@shape
def heart():
    """Heart."""
    pts = []
    for i in range(200):
        t = 2 * math.pi * i / 200
        pts.append((16 * math.sin(t) ** 3, 13 * math.cos(t) - 5 * math.cos(2 * t) - 2 * math.cos(3 * t) - math.cos(4 * t)))
    # A light closing and opening rounds the two cusps so neither reads as a sub-millimetre slit or spike.
    return finish(P(pts), close=0.4, open_=0.3)



@shape
def moon():
    """Crescent moon with rounded horns."""
    crescent = E(50, 50, 42).difference(E(68, 58, 36))
    return finish(crescent, open_=3)


@shape
def airplane():
    """Airliner seen from above: fuselage, swept wings, tailplane."""
    fuselage = C((50, 8), (50, 92), 5.5)
    wing = P([(48, 62), (6, 40), (4, 34), (48, 46)]).buffer(1.2)
    engine = C((28, 47), (28, 38), 3.2)
    tailplane = P([(48, 22), (32, 10), (32, 6), (48, 12)]).buffer(1.2)
    return finish(U(fuselage, sym(U(wing, engine, tailplane))))


@shape
def sailboat():
    """Sailboat: hull, mast, mainsail, jib and a pennant."""
    hull = P([(6, 26), (94, 26), (80, 10), (20, 10)]).buffer(1)
    mast = C((50, 24), (50, 96), 2.8)
    main = P([(52, 30), (52, 92), (86, 32)]).buffer(1)
    jib = P([(48, 32), (48, 84), (18, 34)]).buffer(1)
    pennant = P([(50, 90), (62, 94), (50, 98)]).buffer(0.8)
    return finish(U(hull, mast, main, jib, pennant))


@shape
def apple():
    """Apple with a stalk and a leaf."""
    body = U(E(38, 44, 25, 29), E(62, 44, 25, 29)).difference(E(50, 76, 7, 6)).difference(E(50, 13, 5, 4))
    stalk = tube([(50, 68), (51, 80), (55, 88)], [2.8, 2.8, 2.8])
    leaf = tube([(53, 80), (62, 86), (72, 88)], [2, 4.5, 1.2])
    return finish(U(body, stalk, leaf))


@shape
def star():
    """Five-pointed star with slightly rounded points."""
    pairs = [(36 * i, 48 if i % 2 == 0 else 21) for i in range(10)]
    return finish(polar((50, 50), pairs).buffer(-1.5).buffer(1.5))
