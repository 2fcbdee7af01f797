"""Box2D's landing, by Box2D's mechanism: knees that can open, and a landing leg stopped alone.

Box2D's step solves every joint and every contact that exists as the step begins, then its
time-of-impact sub-step (``b2World::SolveTOI``) catches each body that went into the ground
during the step and stops it with its contacts alone: the TOI island holds the touching body and
the static ground, never a joint. A lower leg that lands is so stopped while the rest of the
walker moves on, its knee joint comes apart, and the next step's solver pulls it together.

The v2 candidate (``toi_landing=True``; registered as PlanarBiped-v2 once it meets issue 27's
goals, ``docs/versions.md``) copies that in three parts, all inside MuJoCo's step:

- ``open_knees`` gives each lower leg two slide dofs (x, z) beside its knee hinge, held at 0 by
  a stiff soft joint equality: the knee can come apart and is pulled back.
- It also adds a *probe* to each lower leg: a copy of its box that generates contacts with the
  ground out to ``PROBE_REACH`` and never takes part in the solver (its margin is negative), so
  the substep before a landing sees where the leg will be.
- ``passive`` (an ``mjcb_passive`` callback, compiled by numba, run by MuJoCo at every substep
  after the velocities are known and before the constraint solver) stops a lower leg that began
  the control step off the ground at the substep its probe says it meets the ground: Box2D's
  contact solver (sequential impulses, no restitution, Coulomb friction) applied to that leg
  alone, its velocity change put into its own knee dofs so that no other body moves. For the
  rest of the control step its knee equality is off and its knee motor holds the speed the stop
  left, as Box2D's sub-step leaves joints and motors out.

The callback reads everything from the simulation's ``userdata`` (its layout below), which the
physics writes at each reset and each step; any other model (no ``userdata`` of this size, or
without the marker) passes through it untouched, and so does a PlanarBiped simulation outside
the env's own step (its substep counter is -1 then: a ``forward`` at a reset or a restore, or a
copy stepped by hand). The physics installs it only around its own step and puts back whatever
was installed before. The callback runs once per ``mj_step`` (the Euler integrator's), after
the velocities are known: its velocity change is seen by the constraint solver of the same
substep, while the equality it switches off leaves that substep's constraint rows as they were
made, so the release takes effect from the next substep on.
"""

from __future__ import annotations

import ctypes
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache

import mujoco
import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from bipedal_mj import mj_layout
from bipedal_mj.model import object_id

LEGS = ("lower_leg_1", "lower_leg_2")
KNEES = ("knee_1", "knee_2")
PROBE_REACH = 0.05  # how far ahead of a landing the probes see (a substep's fall is ~0.01)
# Box2D's time-of-impact target: the cores 3 linear slops inside the two skins of 0.01 each
# (b2_linearSlop 0.005), with its tolerance of a quarter slop.
TOI_SEPARATION = 0.02 - 3 * 0.005 + 0.25 * 0.005
FRICTION = float(np.sqrt(0.2 * 2.5))  # Box2D mixes the legs' 0.2 and the ground's 2.5
# Box2D's polygons touch (a contact is made and solved with the step) within their two skins.
BOX2D_TOUCHING = 2 * 0.01
# The equality that pulls an opened knee together. Chosen on the one-step seeds 0-5
# (comparison.studies.landing_v2): with a time constant of 0.02 s the knees part by 1.77 cm at
# landings and 0.15 cm elsewhere (Box2D: 2.1 and 0.14, docs/logs/landing_v2-2026-12-19.txt),
# with the one-step error of 0.04 s (mean squared scaled 0.836 with either); 0.01 s keeps
# them nearly shut (0.5 cm at landings) and gives 0.922.
KNEE_SOLREF = (0.02, 1.0)
RELEASE_KNEE = True  # a stopped leg's knee equality stays off for the rest of the control step
HOLD_MOTOR = True  # a stopped leg's knee motor holds the speed the stop left
IMPULSE_ITERATIONS = 60

# userdata layout (float64): the header, then one block per lower leg.
MAGIC = 27182.8  # marks a PlanarBiped model's userdata
MARK = 0  # where MAGIC is
OUTSIDE_STEP = -1.0  # SUBSTEP's value outside the env's own rollout: the callback does nothing
SUBSTEP, DT, MU, TARGET, TOUCHING, ROOT, RELEASE, HOLD = 1, 2, 3, 4, 5, 6, 7, 8
HEADER = 9
(PROBE, BODY, MASS, INERTIA, JOINT_X, JOINT_Z, JOINT_HINGE, DOF_X, DOF_Z, DOF_HINGE, ROTOR,
 EQ_X, EQ_Z, AIRBORNE, STOPPED) = range(15)  # fmt: skip
LEG_BLOCK = 15
N_USERDATA = HEADER + 2 * LEG_BLOCK
MAX_POINTS = 16


def open_knees(spec: mujoco.MjSpec) -> None:
    """Edit the walker's spec: knees that can open, probes on the lower legs, and room in
    userdata for the callback."""
    spec.nuserdata = N_USERDATA
    for leg, knee in zip(LEGS, KNEES, strict=True):
        body = spec.body(leg)
        for axis, direction in (("x", [1, 0, 0]), ("z", [0, 0, 1])):
            body.add_joint(
                name=f"{knee}_{axis}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=direction,
                armature=0.0, damping=0.0,
            )  # fmt: skip
            spec.add_equality(
                name=f"{knee}_{axis}", type=mujoco.mjtEq.mjEQ_JOINT, name1=f"{knee}_{axis}",
                data=np.zeros(12), solref=list(KNEE_SOLREF), solimp=[0.99, 0.999, 0.001, 0.5, 2],
                objtype=mujoco.mjtObj.mjOBJ_JOINT,
            )  # fmt: skip
        geom = spec.geom(leg)
        body.add_geom(
            name=f"{leg}_probe", type=geom.type, size=geom.size, pos=geom.pos, quat=geom.quat,
            contype=geom.contype, conaffinity=geom.conaffinity, mass=0.0, group=5,
            margin=-1.0, gap=1.0 + PROBE_REACH, rgba=[0, 0, 0, 0],
        )  # fmt: skip


def userdata_row(model: mujoco.MjModel, touching: float = BOX2D_TOUCHING) -> np.ndarray:
    """The userdata every simulation of ``model`` (built with ``open_knees``) starts with; a leg
    closer to the ground than ``touching`` as a control step begins is on it (Box2D's skins)."""

    def find(obj: mujoco.mjtObj, name: str) -> int:
        return object_id(model, obj, name, "the walker's model (for its landing)")

    obj = mujoco.mjtObj
    row = np.zeros(N_USERDATA)
    row[[MARK, SUBSTEP, DT, MU]] = MAGIC, OUTSIDE_STEP, model.opt.timestep, FRICTION
    row[[TARGET, TOUCHING]] = TOI_SEPARATION, touching
    row[ROOT] = model.body_rootid[find(obj.mjOBJ_BODY, LEGS[0])]
    row[RELEASE], row[HOLD] = float(RELEASE_KNEE), float(HOLD_MOTOR)
    for k, (leg, knee) in enumerate(zip(LEGS, KNEES, strict=True)):
        block = row[HEADER + k * LEG_BLOCK : HEADER + (k + 1) * LEG_BLOCK]
        body = find(obj.mjOBJ_BODY, leg)
        joints = [find(obj.mjOBJ_JOINT, j) for j in (f"{knee}_x", f"{knee}_z", knee)]
        block[PROBE] = find(obj.mjOBJ_GEOM, f"{leg}_probe")
        block[BODY], block[MASS] = body, model.body_mass[body]
        block[INERTIA] = inertia_about_y(model, body)
        block[[JOINT_X, JOINT_Z, JOINT_HINGE]] = joints
        block[[DOF_X, DOF_Z, DOF_HINGE]] = model.jnt_dofadr[joints]
        block[ROTOR] = model.jnt_dofadr[find(obj.mjOBJ_JOINT, f"rotor_{knee}")]
        block[[EQ_X, EQ_Z]] = [find(obj.mjOBJ_EQUALITY, f"{knee}_{a}") for a in "xz"]
    return row


def scaled_row(row: np.ndarray, leg_mass_scales, friction_scale: float) -> np.ndarray:
    """``row`` (``userdata_row``'s) for a walker whose lower legs' masses and inertias are
    scaled by ``leg_mass_scales`` (lower leg 1, 2) and whose ground friction by
    ``friction_scale`` (``bipedal_mj.domain``)."""
    out = row.copy()
    out[MU] *= friction_scale
    for k, scale in enumerate(leg_mass_scales):
        block = HEADER + k * LEG_BLOCK
        out[block + MASS] *= scale
        out[block + INERTIA] *= scale
    return out


def inertia_about_y(model: mujoco.MjModel, body: int) -> float:
    """``body``'s moment of inertia about the y axis of its frame (the plane's normal), from its
    principal moments and their frame."""
    axes = np.zeros(9)
    mujoco.mju_quat2Mat(axes, model.body_iquat[body])
    axes = axes.reshape(3, 3)  # columns: the principal axes in the body frame
    return float(axes[1] @ (model.body_inertia[body] * axes[1]))


# -- the compiled callback ----------------------------------------------------------------------


@intrinsic
def _address(typingctx, pointer):
    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], ir.IntType(64))

    return types.int64(types.voidptr), codegen


@intrinsic
def _pointer(typingctx, address):
    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(8).as_pointer())

    return types.voidptr(types.int64), codegen


_M_NUSERDATA = mj_layout.offset("mjModel", "nuserdata")
_M_NV = mj_layout.offset("mjModel", "nv")
_D = {f: mj_layout.offset("mjData", f) for f in (
    "userdata", "ncon", "contact", "qvel", "eq_active", "xipos", "xaxis", "xanchor", "cvel",
    "subtree_com",
)}  # fmt: skip
_D_USERDATA, _D_NCON, _D_CONTACT, _D_QVEL = _D["userdata"], _D["ncon"], _D["contact"], _D["qvel"]
_D_EQ, _D_XIPOS, _D_XAXIS, _D_XANCHOR = _D["eq_active"], _D["xipos"], _D["xaxis"], _D["xanchor"]
_D_CVEL, _D_SUBTREE = _D["cvel"], _D["subtree_com"]
_C_SIZE = mj_layout.size("mjContact")
_C_DIST, _C_POS = mj_layout.offset("mjContact", "dist"), mj_layout.offset("mjContact", "pos")
_C_FRAME, _C_GEOM = mj_layout.offset("mjContact", "frame"), mj_layout.offset("mjContact", "geom")


@numba.njit(inline="always")
def _int(address):  # pragma: no cover (compiled)
    return numba.carray(_pointer(address), (1,), np.int32)[0]


@numba.njit(inline="always")
def _doubles(address, n):  # pragma: no cover (compiled)
    return numba.carray(_pointer(address), (n,), np.float64)


@numba.njit(inline="always")
def _pointer_at(base, offset):  # pragma: no cover (compiled): the pointer stored at base + offset
    return numba.carray(_pointer(base + offset), (1,), np.int64)[0]


@numba.njit
def stop_alone(mass, inertia, rx, rz, nx, nz, count, mu, v):  # pragma: no cover (compiled)
    """Box2D's contact solver for one body against static ground: sequential impulses on the
    ``count`` points (r from the centre of mass, n from the ground to the body), no
    restitution, friction ``mu``; ``v`` (vx, vz, omega about +y) is changed in place."""
    normal = np.zeros(count)
    tangent = np.zeros(count)
    for _ in range(IMPULSE_ITERATIONS):
        for i in range(count):
            for friction in (True, False):
                dx, dz = (nz[i], -nx[i]) if friction else (nx[i], nz[i])
                arm = rz[i] * dx - rx[i] * dz
                effective = 1.0 / (1.0 / mass + arm * arm / inertia)
                speed = (v[0] + v[2] * rz[i]) * dx + (v[1] - v[2] * rx[i]) * dz
                if friction:
                    old = tangent[i]
                    bound = mu * normal[i]
                    tangent[i] = min(max(old - effective * speed, -bound), bound)
                    impulse = tangent[i] - old
                else:
                    old = normal[i]
                    normal[i] = max(old - effective * speed, 0.0)
                    impulse = normal[i] - old
                px, pz = impulse * dx, impulse * dz
                v[0] += px / mass
                v[1] += pz / mass
                v[2] += (rz[i] * px - rx[i] * pz) / inertia


@numba.njit
def _passive(m, d):  # pragma: no cover (compiled)
    if _int(_address(m) + _M_NUSERDATA) != N_USERDATA:
        return
    base = _address(d)
    user = _doubles(_pointer_at(base, _D_USERDATA), N_USERDATA)
    if user[MARK] != MAGIC or user[SUBSTEP] < 0.0:
        return
    first = user[SUBSTEP] == 0.0
    user[SUBSTEP] += 1.0
    qvel = _doubles(_pointer_at(base, _D_QVEL), _int(_address(m) + _M_NV))
    ncon = _int(base + _D_NCON)
    contacts = _pointer_at(base, _D_CONTACT)
    for k in range(2):
        leg = user[HEADER + k * LEG_BLOCK : HEADER + (k + 1) * LEG_BLOCK]
        probe, body = int(leg[PROBE]), int(leg[BODY])
        hinge_dof, rotor = int(leg[DOF_HINGE]), int(leg[ROTOR])
        if first:
            leg[STOPPED] = 0.0
            leg[AIRBORNE] = 1.0
            for c in range(ncon):
                at = contacts + c * _C_SIZE
                if _probe_side(at, probe) != 0.0 and _doubles(at + _C_DIST, 1)[0] < user[TOUCHING]:
                    leg[AIRBORNE] = 0.0
        if leg[STOPPED] != 0.0:
            if user[HOLD] != 0.0:
                qvel[rotor] = qvel[hinge_dof]  # the motor holds the knee's speed
            continue
        if leg[AIRBORNE] == 0.0:
            continue
        _stop_if_landing(base, user, leg, qvel, contacts, ncon, probe, body)


@numba.njit(inline="always")
def _probe_side(at, probe):  # pragma: no cover (compiled)
    """For the contact at ``at``: 0 if ``probe`` is not in it, else the sign that turns its
    normal (from geom[0] to geom[1]) into the one from the ground to the leg."""
    geoms = numba.carray(_pointer(at + _C_GEOM), (2,), np.int32)
    if geoms[0] == probe:
        return -1.0
    return 1.0 if geoms[1] == probe else 0.0


@numba.njit
def _stop_if_landing(base, user, leg, qvel, contacts, ncon, probe, body):  # pragma: no cover
    xipos = _doubles(_pointer_at(base, _D_XIPOS) + 24 * body, 3)
    root = int(user[ROOT])
    anchor = _doubles(_pointer_at(base, _D_SUBTREE) + 24 * root, 3)
    cvel = _doubles(_pointer_at(base, _D_CVEL) + 48 * body, 6)  # rot, lin at the root's subtree com
    omega = cvel[1]
    # The centre of mass's velocity: lin + rot x (com - reference point), in x and z.
    ox, oz = xipos[0] - anchor[0], xipos[2] - anchor[2]
    vx = cvel[3] + cvel[1] * oz - cvel[2] * (xipos[1] - anchor[1])
    vz = cvel[5] + cvel[0] * (xipos[1] - anchor[1]) - cvel[1] * ox
    dt, target = user[DT], user[TARGET]
    rx, rz = np.zeros(MAX_POINTS), np.zeros(MAX_POINTS)
    nx, nz = np.zeros(MAX_POINTS), np.zeros(MAX_POINTS)
    count, hit = 0, False
    for c in range(ncon):
        at = contacts + c * _C_SIZE
        sign = _probe_side(at, probe)
        if sign == 0.0:
            continue
        frame = _doubles(at + _C_FRAME, 3)
        pos = _doubles(at + _C_POS, 3)
        dist = _doubles(at + _C_DIST, 1)[0]
        n_x, n_z = sign * frame[0], sign * frame[2]
        norm = np.sqrt(n_x * n_x + n_z * n_z)
        if norm < 1e-9:
            continue
        n_x, n_z = n_x / norm, n_z / norm
        r_x, r_z = pos[0] - xipos[0], pos[2] - xipos[2]
        approach = (vx + omega * r_z) * n_x + (vz - omega * r_x) * n_z
        ahead = dist + dt * approach  # the gap at the substep's end
        if ahead < target or dist < user[TOUCHING]:
            hit = True
        if ahead < user[TOUCHING] and count < MAX_POINTS:
            rx[count], rz[count], nx[count], nz[count] = r_x, r_z, n_x, n_z
            count += 1
    if not hit or count == 0:  # nothing to stop it with (a leg moving off again)
        return
    v = np.array([vx, vz, omega])
    stop_alone(leg[MASS], leg[INERTIA], rx, rz, nx, nz, count, user[MU], v)
    # The change goes into the leg's own dofs (slide x, slide z, hinge): columns of the map from
    # them to its centre of mass's (vx, vz, omega).
    axes = _pointer_at(base, _D_XAXIS)
    anchors = _pointer_at(base, _D_XANCHOR)
    a = np.zeros((3, 3))
    for j in range(3):
        joint = int(leg[JOINT_X + j])
        axis = _doubles(axes + 24 * joint, 3)
        if j < 2:  # a slide moves the leg along its axis
            a[0, j], a[1, j] = axis[0], axis[2]
        else:  # the hinge turns it about its anchor
            p = _doubles(anchors + 24 * joint, 3)
            px, py, pz = xipos[0] - p[0], xipos[1] - p[1], xipos[2] - p[2]
            a[0, j] = axis[1] * pz - axis[2] * py
            a[1, j] = axis[0] * py - axis[1] * px
            a[2, j] = axis[1]
    dq = _solve3(a, np.array([v[0] - vx, v[1] - vz, v[2] - omega]))
    for j in range(3):
        qvel[int(leg[DOF_X + j])] += dq[j]
    if user[HOLD] != 0.0:
        qvel[int(leg[ROTOR])] = qvel[int(leg[DOF_HINGE])]
    if user[RELEASE] != 0.0:
        last = int(max(leg[EQ_X], leg[EQ_Z]))
        eq = numba.carray(_pointer(_pointer_at(base, _D_EQ)), (last + 1,), np.uint8)
        eq[int(leg[EQ_X])] = 0
        eq[int(leg[EQ_Z])] = 0
    leg[STOPPED] = 1.0


@numba.njit
def _solve3(a, b):  # pragma: no cover (compiled): a 3x3 system by Cramer's rule
    def det(m):
        return (
            m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
            - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
            + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0])
        )

    whole = det(a)
    out = np.zeros(3)
    for j in range(3):
        replaced = a.copy()
        replaced[:, j] = b
        out[j] = det(replaced) / whole
    return out


@cache
def _compiled() -> numba.core.ccallback.CFunc:
    # Kept (cached) for the process's life: MuJoCo holds a pointer into its machine code.
    return numba.cfunc(types.void(types.voidptr, types.voidptr))(_passive)


def callback() -> ctypes._CFuncPtr:
    """The compiled ``mjcb_passive`` (compiled on first use: about 7 s)."""
    return _compiled().ctypes


@contextmanager
def installed() -> Iterator[None]:
    """``callback()`` as MuJoCo's mjcb_passive for the duration, then whatever was before."""
    before = mujoco.get_mjcb_passive()
    mujoco.set_mjcb_passive(callback())
    try:
        yield
    finally:
        mujoco.set_mjcb_passive(before)
