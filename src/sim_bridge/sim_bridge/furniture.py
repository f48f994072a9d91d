"""Furniture models: each piece as labelled upright boxes in its own frame.

Every builder returns ``(size, parts)`` for an item whose frame has its origin at the
bottom centre of its bounding box and its front along +x (see scene_format). Dimensions
are common real-world ones (desk height 0.72-0.76 m, seat height 0.45 m, counter height
0.90 m, ...); the generator draws them from the ranges given in
docs/room_generation_rules.md.
"""
from __future__ import annotations

from sim_bridge.scene_format import Part

#: Thickness of table tops, metres.
TOP_THICKNESS_M = 0.03
#: Side of a square table leg, metres.
LEG_SIDE_M = 0.05


def _box(label, size, centre):
    return Part(label, 'box', tuple(float(s) for s in size), tuple(float(c) for c in centre))


def table(depth, width, height, drawer_side=0, top_label='tableTop'):
    """A table on four legs (desk, dining table, coffee table).

    Parameters
    ----------
    depth, width, height : float, metres
        Extents along the item's x (front-back) and y, and the top's upper surface height.
    drawer_side : {-1, 0, 1}
        Put a drawer block under the top on the -y or +y side (0: none).
    """
    t = TOP_THICKNESS_M
    parts = [_box(top_label, (depth, width, t), (0.0, 0.0, height - t / 2.0))]
    leg_h = height - t
    lx, ly = depth / 2.0 - 0.03 - LEG_SIDE_M / 2.0, width / 2.0 - 0.03 - LEG_SIDE_M / 2.0
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(_box('tableLeg', (LEG_SIDE_M, LEG_SIDE_M, leg_h),
                              (sx * lx, sy * ly, leg_h / 2.0)))
    if drawer_side:
        dw, dh = 0.40, 0.14
        y_outer = width / 2.0 - 0.03 - LEG_SIDE_M - 0.01
        parts.append(_box('tableDrawer', (depth - 0.2, dw, dh),
                          (0.04, drawer_side * (y_outer - dw / 2.0), height - t - dh / 2.0)))
    return (depth, width, height), tuple(parts)


def cabinet_block(depth, width, height):
    """A closed block with a top (counter, cabinet, TV stand, nightstand).

    The body is labelled ``tableDrawer`` (what one sees of it is drawer and door fronts),
    the top ``tableTop``.
    """
    t = 0.03
    parts = (_box('tableDrawer', (depth - 0.02, width - 0.02, height - t),
                  (-0.01, 0.0, (height - t) / 2.0)),
             _box('tableTop', (depth, width, t), (0.0, 0.0, height - t / 2.0)))
    return (depth, width, height), parts


def chair(seat=0.45, seat_height=0.45, back_height=0.45):
    """A four-legged chair; its front (+x) is the seat's front edge."""
    t = 0.05
    parts = [_box('chairBase', (seat, seat, t), (0.0, 0.0, seat_height - t / 2.0))]
    leg = 0.04
    off = seat / 2.0 - leg / 2.0 - 0.01
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(_box('chairBase', (leg, leg, seat_height - t),
                              (sx * off, sy * off, (seat_height - t) / 2.0)))
    x0 = -seat / 2.0
    parts.append(_box('chairBack', (0.02, seat - 0.04, back_height),
                      (x0 + 0.01, 0.0, seat_height + back_height / 2.0)))
    parts.append(_box('chairBackRest', (0.03, seat - 0.04, back_height),
                      (x0 + 0.035, 0.0, seat_height + back_height / 2.0)))
    return (seat, seat, seat_height + back_height), tuple(parts)


def armchair(depth=0.8, width=0.8):
    """An upholstered armchair: seat block, back cushion, rear of the back."""
    seat_h, back_h = 0.42, 0.85
    parts = (_box('chairBase', (depth - 0.2, width, seat_h), (0.1, 0.0, seat_h / 2.0)),
             _box('chairBackRest', (0.15, width, back_h), (-depth / 2.0 + 0.05 + 0.075, 0.0,
                                                           back_h / 2.0)),
             _box('chairBack', (0.05, width, back_h), (-depth / 2.0 + 0.025, 0.0, back_h / 2.0)))
    return (depth, width, back_h), parts


def sofa(depth, width, seat_height=0.42, back_height=0.85, arm_height=0.62):
    """A sofa: seat block between two arms, back rest behind."""
    arm_w, back_d = 0.2, 0.2
    parts = (_box('sofaBase', (depth - back_d, width - 2 * arm_w, seat_height),
                  (back_d / 2.0, 0.0, seat_height / 2.0)),
             _box('sofaArm', (depth, arm_w, arm_height), (0.0, -(width - arm_w) / 2.0,
                                                          arm_height / 2.0)),
             _box('sofaArm', (depth, arm_w, arm_height), (0.0, (width - arm_w) / 2.0,
                                                         arm_height / 2.0)),
             _box('sofaBackRest', (back_d, width - 2 * arm_w, back_height),
                  (-(depth - back_d) / 2.0, 0.0, back_height / 2.0)))
    return (depth, width, back_height), parts


def bed(length, width, mattress_top=0.5, head_height=1.0):
    """A bed with its head board at -x and its foot at +x.

    Parts: head board and side rails (``bedSide``), frame and mattress (``bed``), a quilt
    over the foot two thirds (``quilt``) and one or two pillows at the head (``pillow``).
    """
    head_t, rail_t = 0.05, 0.04
    inner_l = length - head_t
    x_mid = head_t / 2.0
    parts = [_box('bedSide', (head_t, width, head_height), (-length / 2.0 + head_t / 2.0, 0.0,
                                                             head_height / 2.0))]
    rail_h = mattress_top - 0.15
    for s in (-1, 1):
        parts.append(_box('bedSide', (inner_l, rail_t, rail_h),
                          (x_mid, s * (width - rail_t) / 2.0, rail_h / 2.0)))
    parts.append(_box('bed', (inner_l, width - 2 * rail_t, mattress_top), (x_mid, 0.0,
                                                                            mattress_top / 2.0)))
    quilt_l, quilt_h = inner_l * 0.68, 0.04
    parts.append(_box('quilt', (quilt_l, width - 2 * rail_t, quilt_h),
                      (length / 2.0 - quilt_l / 2.0, 0.0, mattress_top + quilt_h / 2.0)))
    n_pillows = 2 if width >= 1.2 else 1
    pillow_w = (width - 2 * rail_t - 0.1) / n_pillows - 0.05
    px = -length / 2.0 + head_t + 0.05 + 0.19
    for k in range(n_pillows):
        py = (k - (n_pillows - 1) / 2.0) * (pillow_w + 0.05)
        parts.append(_box('pillow', (0.38, pillow_w, 0.12), (px, py, mattress_top + 0.06)))
    return (length, width, max(head_height, mattress_top + 0.12)), tuple(parts)


def shelf(depth, width, height, levels):
    """An open shelf: two sides, a back panel and ``levels`` boards (the top one included).

    Every board is a ``shelfRack`` part, at the heights of :func:`board_tops`.
    """
    side_t, back_t, board_t = 0.02, 0.01, 0.02
    parts = [_box('shelfRack', (depth, side_t, height), (0.0, s * (width - side_t) / 2.0,
                                                          height / 2.0)) for s in (-1, 1)]
    inner_w = width - 2 * side_t
    parts.append(_box('shelfRack', (back_t, inner_w, height), (-depth / 2.0 + back_t / 2.0, 0.0,
                                                                height / 2.0)))
    for top in board_tops(height, levels):
        parts.append(_box('shelfRack', (depth - back_t, inner_w, board_t),
                          (back_t / 2.0, 0.0, top - board_t / 2.0)))
    return (depth, width, height), tuple(parts)


def board_tops(height, levels):
    """Upper-surface heights of a shelf's ``levels`` boards, metres, bottom first.

    The lowest board's top is 5 cm above the floor, the last one is the shelf's top.
    """
    if levels < 2:
        return [height]
    step = (height - 0.05) / (levels - 1)
    return [0.05 + step * k for k in range(levels - 1)] + [height]


def cpu(depth=0.45, width=0.2, height=0.42):
    """A desktop computer tower: front face, top and the rest of the case (sides)."""
    ft, tt = 0.02, 0.02
    parts = (_box('cpuFront', (ft, width, height), (depth / 2.0 - ft / 2.0, 0.0, height / 2.0)),
             _box('cpuSide', (depth - ft, width, height - tt), (-ft / 2.0, 0.0,
                                                               (height - tt) / 2.0)),
             _box('cpuTop', (depth - ft, width, tt), (-ft / 2.0, 0.0, height - tt / 2.0)))
    return (depth, width, height), parts


def printer(depth=0.4, width=0.45, height=0.25):
    """A desktop printer: the front with the paper tray and the rest of the case."""
    ft = 0.03
    parts = (_box('printerFront', (ft, width, height), (depth / 2.0 - ft / 2.0, 0.0, height / 2.0)),
             _box('printerSide', (depth - ft, width, height), (-ft / 2.0, 0.0, height / 2.0)))
    return (depth, width, height), parts
