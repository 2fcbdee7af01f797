"""Where MuJoCo's C structs keep their fields, for compiled callbacks that read them.

A physics callback (``mjcb_passive``) gets bare ``mjModel*`` and ``mjData*`` pointers. These
offsets come from the installed MuJoCo's own declarations (``mujoco.introspect``), laid out by
ctypes with the platform's C rules, and are checked against a live model and data at import:
a MuJoCo whose structs do not match raises here rather than letting a callback read garbage.
"""

from __future__ import annotations

import ctypes
from functools import cache

import mujoco
from mujoco.introspect import structs as declared

_SCALARS = {
    "mjtNum": ctypes.c_double, "float": ctypes.c_float, "double": ctypes.c_double,
    "int": ctypes.c_int, "unsigned int": ctypes.c_uint, "mjtSize": ctypes.c_int64,
    "size_t": ctypes.c_size_t, "uintptr_t": ctypes.c_size_t, "mjtBool": ctypes.c_ubyte,
    "mjtByte": ctypes.c_ubyte, "char": ctypes.c_char, "uint64_t": ctypes.c_uint64,
    "int64_t": ctypes.c_int64, "uint8_t": ctypes.c_uint8,
}  # fmt: skip


def _ctype(decl) -> type:
    kind = type(decl).__name__
    if kind == "PointerType":
        return ctypes.c_void_p
    if kind == "ArrayType":
        out = _ctype(decl.inner_type)
        for extent in reversed(decl.extents):
            out = out * extent
        return out
    if kind == "AnonymousStructDecl":  # mjVisual's groups
        return _anonymous(decl)
    name = decl.name
    if name in _SCALARS:
        return _SCALARS[name]
    if name in declared.STRUCTS:
        return _struct(name)
    if name.startswith("mjt"):  # an enum
        return ctypes.c_int
    raise TypeError(f"no C layout for MuJoCo's type {name!r}")


@cache
def _struct(name: str) -> type:
    fields = [(f.name, _ctype(f.type)) for f in declared.STRUCTS[name].fields]
    return type(name, (ctypes.Structure,), {"_fields_": fields})


def _anonymous(decl) -> type:
    fields = [(f.name, _ctype(f.type)) for f in decl.fields]
    return type("anonymous", (ctypes.Structure,), {"_fields_": fields})


def offset(struct: str, field: str) -> int:
    """Byte offset of ``field`` in MuJoCo's C struct ``struct`` (e.g. ``"mjData"``)."""
    return getattr(_struct(struct), field).offset


def size(struct: str) -> int:
    """sizeof(``struct``)."""
    return ctypes.sizeof(_struct(struct))


def _check() -> None:
    """The layout read from the declarations is the installed library's: compare size and
    pointer fields of a live model and data, and the contacts of a box on a plane, with what
    the bindings report."""
    model = mujoco.MjModel.from_xml_string(
        "<mujoco><size nuserdata='3'/><worldbody><geom type='plane' size='1 1 1'/>"
        "<body name='box' pos='0 0 .09'><freejoint/><geom type='box' size='.1 .1 .1'/></body>"
        "</worldbody><equality><weld body1='box' active='false'/></equality></mujoco>"
    )
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    version = f"MuJoCo {mujoco.__version__}"

    def read(address: int, ctype) -> int | float:
        return ctype.from_address(address).value

    def expect(ok: bool, what: str) -> None:
        if not ok:
            raise ImportError(f"{version}'s {what} is not where bipedal_mj.mj_layout expects it")

    for field in ("nq", "nv", "nuserdata", "nbody", "njnt"):
        at = model._address + offset("mjModel", field)
        expect(read(at, ctypes.c_int) == getattr(model, field), f"mjModel.{field}")
    for field in ("body_mass", "body_inertia", "jnt_dofadr"):
        at = model._address + offset("mjModel", field)
        expect(read(at, ctypes.c_void_p) == getattr(model, field).ctypes.data, f"mjModel.{field}")
    for field in ("qvel", "userdata", "eq_active", "xipos", "xaxis", "xanchor", "cvel",
                  "subtree_com"):  # fmt: skip
        at = data._address + offset("mjData", field)
        expect(read(at, ctypes.c_void_p) == getattr(data, field).ctypes.data, f"mjData.{field}")
    expect(read(data._address + offset("mjData", "ncon"), ctypes.c_int) == data.ncon > 1, "ncon")
    first = read(data._address + offset("mjData", "contact"), ctypes.c_void_p)
    for i in range(data.ncon):
        at = first + i * size("mjContact")
        contact = data.contact[i]
        expect(read(at + offset("mjContact", "dist"), ctypes.c_double) == contact.dist, "dist")
        geom = (ctypes.c_int * 2).from_address(at + offset("mjContact", "geom"))
        expect(list(geom) == list(contact.geom), "mjContact.geom")
        frame = (ctypes.c_double * 9).from_address(at + offset("mjContact", "frame"))
        expect(list(frame) == list(contact.frame), "mjContact.frame")
        pos = (ctypes.c_double * 3).from_address(at + offset("mjContact", "pos"))
        expect(list(pos) == list(contact.pos), "mjContact.pos")
        exclude = read(at + offset("mjContact", "exclude"), ctypes.c_int)
        expect(exclude == contact.exclude, "mjContact.exclude")


_check()
