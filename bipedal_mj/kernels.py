"""The compiled step: every numba kernel of a control step, and the per-walker row functions that
the fused readout kernel inlines.

One ``env.step`` is ``BipedTask.step`` -> ``BipedPhysics.step`` (``drive``, ``windows_that_moved``
and ``place`` for the tiles, MuJoCo's rollout, ``listen`` for the legs' contact flags,
``events``) -> ``outcomes`` (readings, lidar, observation, reward and episode end of every walker
in one pass). The modules around it hold the Python side and the numbers: ``observation`` and
``reward`` their spaces, weights and documented rules, ``lidar`` the rays, ``physics`` the motors
and the tile window.

This module imports nothing of the project: every number a kernel applies comes in as an
argument. numba's disk cache checks only the source file of the function it caches and freezes
the globals a kernel reads, so a kernel reading another module's constant (or inlining another
module's function) would be left stale by an edit of that module; here an edit of this file is
the only thing that changes compiled code, and numba sees it.

The structures below are passed as plain tuples (``plain``): numba types a tuple from a C
fingerprint, but a NamedTuple through Python, which doubled a call's overhead (about 2 us).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np


def plain(struct: tuple) -> tuple:
    """``struct`` (a NamedTuple, holding arrays, numbers or more of them) as plain tuples."""
    return tuple(plain(field) if isinstance(field, tuple) else field for field in struct)


class Rays(NamedTuple):
    """The lidar's rays, as ``cast_row`` casts them (values: ``bipedal_mj.lidar``)."""

    dx: np.ndarray  # (rays,) each ray's end relative to its start, x
    dy: np.ndarray  # (rays,) and y
    reach: float  # a ray's length
    terrain_step: float  # the ground polyline's vertex spacing
    segments: int  # ground segments a ray can reach, from the one under its start


class ObservationLayout(NamedTuple):
    """Where ``observe_row`` puts each reading, and its scaling (``bipedal_mj.observation``).
    Index 0 is the hull angle, 1-3 the scaled angular and centre-of-mass velocities."""

    angular_velocity: float  # obs[1] = this * hull angular velocity
    vx: float  # obs[2] = this * hull x velocity
    vy: float  # obs[3] = this * hull y velocity
    angle_columns: np.ndarray  # (4,) hip 1, knee 1, hip 2, knee 2 angles ...
    angle_offsets: np.ndarray  # (4,) ... plus these
    speed_columns: np.ndarray  # (4,) their speeds ...
    speed_scales: np.ndarray  # (4,) ... times these
    contact_columns: np.ndarray  # (2,) the lower legs' ground flags
    lidar_column: int  # the first lidar fraction's; the rest follow


class StepRules(NamedTuple):
    """The task's fixed numbers that ``outcomes`` applies (made once, in ``bipedal_mj.task``)."""

    rays: Rays
    observation: ObservationLayout
    end_x: float  # reaching past this x ends the episode


class Walkers(NamedTuple):
    """The walkers as ``outcomes`` reads them: the physics' live arrays, remade by the physics
    whenever one of them is replaced (the lidar's course arrays grow at a reset)."""

    qpos: np.ndarray  # (n, nq) the simulations' whole qpos ...
    qvel: np.ndarray  # (n, nv) ... and qvel
    qpos_columns: np.ndarray  # (7,) where hull x, z, pitch, hip 1, knee 1, hip 2, knee 2 are
    qvel_columns: np.ndarray  # (7,) ... in them
    hull_origin: np.ndarray  # (2,) the hull frame's origin where qpos is 0
    hull_com: np.ndarray  # (2,) the hull's centre of mass in its frame
    leg_flags: np.ndarray  # (n, 2) bool, the lower legs' ground flags
    ground_y: np.ndarray  # (n, vertices) each course's polyline heights (``Lidar.course``)
    boxes: np.ndarray  # (n, most boxes, 4) its obstacles, sorted by x_min
    edges: np.ndarray  # (n, most boxes, 4, 4) their edges
    n_boxes: np.ndarray  # (n,) how many boxes each course has


class Scoring(NamedTuple):
    """The task's running scores: the weights and the shaping's last x and hull angle, (n,),
    which ``outcomes`` moves on to this step's."""

    weights: np.ndarray  # (4,) forward, angle, ctrl, fall (``reward.weight_array``)
    prev_x: np.ndarray
    prev_angle: np.ndarray


class Outcomes(NamedTuple):
    """What ``outcomes`` writes for each of n walkers."""

    readings: np.ndarray  # (n, N_READINGS) ``read_row``'s
    lidar: np.ndarray  # (n, rays) fractions of the rays' reach
    obs: np.ndarray  # (n, 24) float32
    terms: np.ndarray  # (n, 4) the reward terms, ``reward.REWARD_TERMS``
    reward: np.ndarray  # (n,)
    fallen: np.ndarray  # (n,) bool
    terminated: np.ndarray  # (n,) bool


# read_row's columns, ``physics.Readings``' order: the hull's six scalars, then the joints'
# angles and their speeds. qpos and qvel hold the hull's three dofs first, then the joints.
X, Y, ANGLE, OMEGA, VX, VY = range(6)
N_JOINTS = 4  # hip 1, knee 1, hip 2, knee 2
JOINT_ANGLES = 6  # first column of the joint angles ...
JOINT_SPEEDS = JOINT_ANGLES + N_JOINTS  # ... and of their speeds
N_READINGS = JOINT_SPEEDS + N_JOINTS
HULL_DOFS = 3  # x, z, pitch: the joints' dofs follow


# -- the fused readout -------------------------------------------------------------------------


@numba.njit(cache=True)
def outcomes(walkers, rules, scoring, actions, hull_contact, out):  # pragma: no cover (compiled)
    """A step's readings, lidar, observation, reward terms and episode ends, per walker, in one
    pass, after the physics stepped under ``actions`` (n, 4), clipped; ``hull_contact`` (n,):
    the hull touched the ground during the step."""
    qpos, qvel, qcols, vcols, origin, com, flags, ground_y, boxes, edges, n_boxes = walkers
    rays, layout, end_x = rules
    weights, prev_x, prev_angle = scoring
    readings, lidar, obs, terms, reward, fallen, terminated = out
    for i in range(len(qpos)):
        r = readings[i]
        read_row(qpos[i], qvel[i], qcols, vcols, origin, com, r)
        x, angle = r[X], r[ANGLE]
        cast_row(rays, x, r[Y], ground_y[i], boxes[i], edges[i], n_boxes[i], lidar[i])
        joint_angles = r[JOINT_ANGLES : JOINT_ANGLES + N_JOINTS]
        joint_speeds = r[JOINT_SPEEDS : JOINT_SPEEDS + N_JOINTS]
        observe_row(
            layout, angle, r[OMEGA], r[VX], r[VY], joint_angles, joint_speeds, flags[i], lidar[i],
            obs[i],
        )  # fmt: skip
        fallen[i] = hull_contact[i] or x < 0
        reward_row(weights, x, prev_x[i], angle, prev_angle[i], actions[i], fallen[i], terms[i])
        # Summed as Python's sum() of the terms did, from 0.0 (so -0.0 reads 0.0).
        reward[i] = 0.0 + terms[i, 0] + terms[i, 1] + terms[i, 2] + terms[i, 3]
        terminated[i] = fallen[i] or x > end_x
        prev_x[i], prev_angle[i] = x, angle


@numba.njit(cache=True, inline="always")
def read_row(qpos, qvel, qcols, vcols, origin, com, out):  # pragma: no cover (compiled)
    """One walker's readings (``N_READINGS`` values, ``physics.Readings``' order) from its qpos
    and qvel, whose columns ``qcols`` and ``vcols`` are the walker's joints: Box2D's frames and
    signs."""
    angle, omega = qpos[qcols[2]], qvel[vcols[2]]
    # Box2D's linearVelocity is the centre of mass's: v_com = v_origin + omega x r_com.
    c, s = np.cos(angle), np.sin(angle)
    rx = c * com[0] - s * com[1]
    ry = s * com[0] + c * com[1]
    out[X], out[Y] = qpos[qcols[0]] + origin[0], qpos[qcols[1]] + origin[1]
    out[ANGLE], out[OMEGA] = angle, omega
    out[VX], out[VY] = qvel[vcols[0]] - omega * ry, qvel[vcols[1]] + omega * rx
    for j in range(N_JOINTS):
        out[JOINT_ANGLES + j] = qpos[qcols[HULL_DOFS + j]]
        out[JOINT_SPEEDS + j] = qvel[vcols[HULL_DOFS + j]]


@numba.njit(cache=True, inline="always")
def cast_row(rays, x, y, ground_y, boxes, edges, n_boxes, out):  # pragma: no cover (compiled)
    """One walker's lidar fractions from (x, y) into ``out``, on its course: the ground polyline
    ``ground_y`` and the first ``n_boxes`` of its obstacle ``boxes`` and their ``edges``."""
    dxs, dys, reach, step, segments = rays
    n_vertices = ground_y.shape[0]
    # From the segment under the hull on, as far as the rays reach.
    first = min(max(int(x // step), 0), n_vertices - 2)
    for k in range(len(dxs)):
        dx, dy = dxs[k], dys[k]
        t = 1.0
        for s in range(first, first + segments):
            a, b = min(s, n_vertices - 1), min(s + 1, n_vertices - 1)
            ax, bx = a * step, b * step
            t = min(t, hit(x, y, dx, dy, ax, ground_y[a], bx, ground_y[b]))
        for j in range(n_boxes):
            x0, y0, x1, y1 = boxes[j, 0], boxes[j, 1], boxes[j, 2], boxes[j, 3]
            if x0 > x + reach:
                break  # sorted by x_min: none further on is in reach
            if x1 < x:
                continue  # behind the hull, out of every ray's reach
            if x0 < x < x1 and y0 < y < y1:
                continue  # Box2D's polygon cast misses a polygon the ray starts inside
            for e in edges[j]:
                t = min(t, hit(x, y, dx, dy, e[0], e[1], e[2], e[3]))
        out[k] = t


@numba.njit(cache=True, inline="always")
def hit(x, y, dx, dy, ax, ay, bx, by):  # pragma: no cover (compiled)
    """Fraction along the ray (x, y) -> (x + dx, y + dy) to segment a-b, or 1.0 if it misses."""
    ex, ey = bx - ax, by - ay
    px, py = ax - x, ay - y
    # Ray (x, y) + t d meets segment a + u e where t = (p x e) / (d x e), u = (p x d) / (d x e).
    denom = dx * ey - dy * ex
    t_num, u_num = px * ey - py * ex, px * dy - py * dx
    # 0 <= t, u <= 1 without dividing: same sign as denom, and no larger than it.
    sign = np.sign(denom)
    t_num, u_num, denom = t_num * sign, u_num * sign, denom * sign
    if 0.0 <= t_num <= denom and 0.0 <= u_num <= denom and denom > 0:
        return t_num / denom
    return 1.0


@numba.njit(cache=True, inline="always")
def observe_row(
    layout, angle, omega, vx, vy, joint_angles, joint_speeds, contacts, lidar, obs
):  # pragma: no cover (compiled)
    """One walker's observation into ``obs`` (24,) from its readings, flags and lidar."""
    (w, sx, sy, angle_columns, angle_offsets, speed_columns, speed_scales, contact_columns,
     lidar_column) = layout  # fmt: skip
    obs[0] = angle
    obs[1] = w * omega
    obs[2] = sx * vx
    obs[3] = sy * vy
    for j in range(len(angle_columns)):
        obs[angle_columns[j]] = joint_angles[j] + angle_offsets[j]
        obs[speed_columns[j]] = joint_speeds[j] * speed_scales[j]
    for leg in range(len(contact_columns)):
        obs[contact_columns[leg]] = contacts[leg]
    for k in range(len(lidar)):
        obs[lidar_column + k] = lidar[k]


@numba.njit(cache=True, inline="always")
def reward_row(weights, x, prev_x, angle, prev_angle, action, fell, terms):  # pragma: no cover
    """One walker's reward terms for a step into ``terms``, in ``REWARD_TERMS`` order; their
    sum is the reward. ``action`` must already be clipped to [-1, 1], as Box2D clips |a| for
    the torque cost. As in Box2D, a fall's reward is the fall penalty alone."""
    if fell:
        terms[0], terms[1], terms[2], terms[3] = 0.0, 0.0, 0.0, weights[3]
        return
    effort = 0.0
    for a in action:
        effort += abs(a)
    terms[0] = weights[0] * (x - prev_x)
    terms[1] = -weights[1] * (abs(angle) - abs(prev_angle))
    terms[2] = -weights[2] * effort
    terms[3] = 0.0


# -- the same rows for chosen walkers (at a reset) -----------------------------------------------


@numba.njit(cache=True)
def read(qpos, qvel, qcols, vcols, rows, origin, com, out):  # pragma: no cover (compiled)
    """``read_row`` of walkers ``rows`` into ``out`` (len(rows), N_READINGS)."""
    for row in range(len(rows)):
        read_row(qpos[rows[row]], qvel[rows[row]], qcols, vcols, origin, com, out[row])


@numba.njit(cache=True)
def cast(rays, x, y, ids, ground_y, boxes, edges, n_boxes, out):  # pragma: no cover (compiled)
    """``cast_row`` from each (x, y), walker ``ids[row]``'s course, into ``out[row]``."""
    for row in range(len(ids)):
        i = ids[row]
        cast_row(rays, x[row], y[row], ground_y[i], boxes[i], edges[i], n_boxes[i], out[row])


@numba.njit(cache=True)
def observe(
    layout, angle, omega, vx, vy, joint_angles, joint_speeds, contacts, lidar, obs
):  # pragma: no cover (compiled)
    """``observe_row`` of each walker's readings (arrays over the walkers) into ``obs``."""
    for i in range(len(angle)):
        observe_row(layout, angle[i], omega[i], vx[i], vy[i], joint_angles[i], joint_speeds[i],
                    contacts[i], lidar[i], obs[i])  # fmt: skip


# -- the physics' step ---------------------------------------------------------------------------


@numba.njit(cache=True)
def clip_if_finite(a, out):  # pragma: no cover (compiled)
    """``out`` = ``a`` clipped to [-1, 1], or False if some value is NaN or infinite (in one
    compiled pass: numpy's isfinite and clip took 2 us of a single env's step)."""
    for i in range(len(a)):
        if not np.isfinite(a[i]):
            return False
        out[i] = min(max(a[i], -1.0), 1.0)
    return True


@numba.njit(cache=True)
def drive(actions, speeds, max_torques, rotor_speeds, torque_limits):  # pragma: no cover
    """Box2D's motor inputs: walker i's rotor j spun at ``speeds[i, j] * sign(a)``, its torque
    bounded by ``max_torques[i, j] * |a|``."""
    for i in range(actions.shape[0]):
        for j in range(actions.shape[1]):
            a = actions[i, j]
            sign = 1.0 if a > 0 else -1.0 if a < 0 else 0.0  # as np.sign, but -0.0 gives 0.0
            rotor_speeds[i, j] = speeds[i, j] * sign
            torque_limits[i, j] = max_torques[i, j] * abs(a)


@numba.njit(cache=True)
def windows_that_moved(
    qpos, rows, origin_x, window, terrain_step, cells, moved, ends
):  # pragma: no cover (compiled)
    """Store the terrain steps that walkers ``rows``' windows (``window``: behind and ahead of
    the hull origin) now end in; put the walkers whose window ends moved into ``moved``, their
    windows' [lo, hi] into ``ends``, and return how many there are. A walker whose state blew
    up (x not finite) keeps its window."""
    count = 0
    for i in rows:
        x = qpos[i, 0] + origin_x
        if not np.isfinite(x):
            continue
        lo, hi = x + window[0], x + window[1]
        lo_cell, hi_cell = lo // terrain_step, hi // terrain_step
        if lo_cell != cells[i, 0] or hi_cell != cells[i, 1]:
            cells[i, 0], cells[i, 1] = lo_cell, hi_cell
            moved[count] = i
            ends[count, 0], ends[count, 1] = lo, hi
            count += 1
    return count


@numba.njit(cache=True)
def place(first, last, tiles, pieces, parked_z):  # pragma: no cover (compiled)
    """Pieces [first, last) onto their tiles (piece j on tile j % n_tiles), in place; a tile
    left without one is parked at ``parked_z``. Only tiles whose piece changes are written.

    ``tiles``: (placed, pos, quat, size, aabb, rbound), a ``TileWindow``'s rows; ``pieces``:
    (pos, quat, size, rbound) of its course's ``Pieces``."""
    placed, pos, quat, size, aabb, rbound = tiles
    piece_pos, piece_quat, piece_size, piece_rbound = pieces
    n_tiles = len(placed)
    for t in range(n_tiles):
        j = first + (t - first) % n_tiles  # the first piece from ``first`` on that goes on t
        want = j if j < last else -1
        if want == placed[t]:
            continue
        placed[t] = want
        if want < 0:
            pos[t, 0], pos[t, 1], pos[t, 2] = 0.0, 0.0, parked_z
            continue
        pos[t], quat[t], size[t] = piece_pos[want], piece_quat[want], piece_size[want]
        # MuJoCo's broadphase reads these bounds, computed from the size at compile time.
        aabb[t, 3:], rbound[t] = piece_size[want], piece_rbound[want]


@numba.njit(cache=True)
def listen(sensordata, first, n_tiles, box2d, pieces, legs):  # pragma: no cover (compiled)
    """Box2D's contact listener for the lower legs over one control step (``LegContacts``).

    ``sensordata`` (n, substeps, ...) as each substep began, its leg-tile sensors from
    ``first`` on (leg 1 on every tile, then leg 2); ``pieces`` (n, tiles): the tiles' pieces
    during the step; ``legs``: (pieces before, touching before, spawn, flags), updated."""
    pieces_before, touching_before, spawn, flags = legs
    n, substeps = sensordata.shape[0], sensordata.shape[1]
    for i in range(n):
        for leg in range(2):
            base = first + leg * n_tiles
            began = ended = landed = any_touch = False
            for j in range(n_tiles):
                touching = sensordata[i, 0, base + j] > 0
                any_touch |= touching
                # Box2D's step first updates its contacts from the positions it starts from. A
                # tile that changed piece ended its old contact and may begin a new one.
                same = pieces[i, j] == pieces_before[i, j]
                was = touching_before[i, leg, j]
                began |= touching and not (was and same)
                ended |= was and not (touching and same)
                # Then its continuous collision stops a foot that would pass into the ground and
                # begins that contact at the time of impact, so a foot landing at walking speed
                # (centimetres per substep) reads 1 at the end of the step it lands in. Here:
                # any contact found at the start of a later substep of the step; one that
                # appears only in the last substep reads 1 a step late, as the step's end state
                # is not sensed.
                later = False
                for k in range(1, substeps):
                    later |= sensordata[i, k, base + j] > 0
                land = later and not touching
                landed |= land
                touching_before[i, leg, j] = touching or (box2d and land)
            if not box2d:
                flags[i, leg] = any_touch
                continue
            # Box2D's EndContact clears the flag. A begin in the same step comes first (the
            # newer contact heads Box2D's contact list), so the end wins.
            if ended or spawn[i]:
                flags[i, leg] = False
            elif began:
                flags[i, leg] = True
            flags[i, leg] |= landed
        spawn[i] = False
        for j in range(n_tiles):
            pieces_before[i, j] = pieces[i, j]


@numba.njit(cache=True)
def events(sensors, hull_sensor, times, expected, hull_contact, diverged):  # pragma: no cover
    """Whether each walker's hull touched the ground at a substep, and whether its clock
    (``times`` after the step) stopped short; returns how many diverged."""
    for i in range(sensors.shape[0]):
        hull_contact[i] = False
        for k in range(sensors.shape[1]):
            hull_contact[i] |= sensors[i, k, hull_sensor] > 0
        diverged[i] = times[i] < expected[i]
    return diverged.sum()
