"""Small rooms built inside the tests: a desk with a chair, a sofa facing a TV stand."""

import numpy as np

from ilcrf_node.scene_data import Arrangement, LabelledRoom, Room, SceneParts


def desk_room(name='desk', desk_xy=(2.0, 3.4), desk_yaw=-np.pi / 2, size=(4.0, 4.0)):
    """A room with one desk (top at 0.74 m) and one chair in front of it.

    The desk's front faces ``desk_yaw``; the chair stands 0.55 m in front of it,
    facing the desk.
    """
    c, s = np.cos(desk_yaw), np.sin(desk_yaw)
    front = np.array([c, s])
    desk = np.asarray(desk_xy, dtype=float)
    chair = desk + 0.65 * front
    chair_yaw = desk_yaw + np.pi
    back = chair + 0.22 * front
    labels = ['tableTop', 'tableLeg', 'tableLeg', 'chairBase', 'chairBackRest']
    side = np.array([-s, c])
    centers = [[*desk, 0.72], [*(desk + 0.55 * side), 0.35], [*(desk - 0.55 * side), 0.35],
               [*chair, 0.21], [*back, 0.7]]
    sizes = [[0.7, 1.2, 0.04], [0.6, 0.04, 0.7], [0.6, 0.04, 0.7], [0.42, 0.42, 0.42],
             [0.04, 0.42, 0.56]]
    yaws = [desk_yaw, desk_yaw, desk_yaw, chair_yaw, desk_yaw]
    parts = SceneParts(labels, np.array(centers), np.array(sizes), np.array(yaws))
    room = Room(name, 'office', np.array([[0.0, 0.0], list(size)]), parts)
    return room, desk, chair, chair_yaw


def desk_arrangement(room_info, rng):
    """Monitor at the back of the desk facing the chair, keyboard in front of it."""
    room, desk, chair, chair_yaw = room_info
    toward_chair = (chair - desk) / np.linalg.norm(chair - desk)
    side = np.array([-toward_chair[1], toward_chair[0]])
    jitter = lambda s: rng.normal(0.0, s)  # noqa: E731
    monitor = desk - 0.15 * toward_chair + jitter(0.08) * side
    keyboard = desk + 0.2 * toward_chair + jitter(0.05) * side
    mouse = keyboard + 0.3 * side
    yaw = np.arctan2(toward_chair[1], toward_chair[0])
    return Arrangement(['monitor', 'keyboard', 'mouse'],
                       np.array([[*monitor, 0.74], [*keyboard, 0.74], [*mouse, 0.74]]),
                       np.array([yaw, yaw, yaw]) + rng.normal(0.0, 0.05, 3))


def desk_training_rooms(n_rooms=4, n_arr=2, seed=0):
    rng = np.random.default_rng(seed)
    rooms = []
    for k in range(n_rooms):
        yaw = -np.pi / 2 + k * np.pi / 2
        xy = {0: (2.0, 3.4), 1: (0.6, 2.0), 2: (2.0, 0.6), 3: (3.4, 2.0)}[k % 4]
        info = desk_room(f'desk{k}', desk_xy=xy, desk_yaw=yaw)
        rooms.append(LabelledRoom(info[0], tuple(desk_arrangement(info, rng)
                                               for _ in range(n_arr))))
    return rooms
