"""Suspension layouts as data: the TOML schema, loading and validation.

A layout file describes one quarter-car suspension the way a multibody
template does: named hardpoints in a stated frame, a mass, centre of mass and
inertia for each body, the joints that connect them, the bushings that
replace some joints in the compliance variant, the strut, the tyre and the
two-mass "component data". Everything is in SI units, in the frame
x forward, y outboard (left wheel), z up, at the design pose.

:func:`load_layout` validates a file completely before anything is built
from it and returns a frozen :class:`Layout`. Every problem raises
:class:`LayoutError` naming the file and the field. DART accepts NaN
masses, impossible inertias and degenerate axes silently and returns wrong
numbers, so nothing reaches it unchecked.

The format is documented in the book's appendix "The layout format".

Examples
--------
>>> import qcar
>>> layout = qcar.load_layout("coaxial")
>>> layout.template, layout.bodies["knuckle"].mass
('coaxial', 44.24)
>>> moved = layout.with_hardpoint("strut_lower", (0.0, 0.75, 0.05))
>>> moved.hardpoints["strut_lower"]
(0.0, 0.75, 0.05)
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

import numpy as np

__all__ = [
    "LayoutError",
    "Body",
    "Joint",
    "Bushing",
    "Strut",
    "Tyre",
    "Layout",
    "load_layout",
    "shipped_layouts",
    "TEMPLATES",
    "JOINT_TYPES",
]

#: Topologies qcar knows, with the bodies and hardpoints each must have.
TEMPLATES = MappingProxyType({
    "double_wishbone": {
        "bodies": ("chassis", "upper_arm", "lower_arm", "knuckle", "tie_rod", "strut_upper", "strut_lower"),
        "hardpoints": ("uca_front", "uca_rear", "uca_outer", "lca_front", "lca_rear", "lca_outer",
                       "tierod_inner", "tierod_outer", "strut_upper", "strut_lower", "wheel_center"),
    },
    "macpherson": {
        "bodies": ("chassis", "lower_arm", "knuckle", "tie_rod", "strut_upper", "strut_lower"),
        "hardpoints": ("lca_front", "lca_rear", "lca_outer", "tierod_inner", "tierod_outer",
                       "strut_upper", "strut_lower", "wheel_center"),
    },
    "coaxial": {
        "bodies": ("chassis", "knuckle", "strut_upper", "strut_lower"),
        "hardpoints": ("strut_upper", "strut_lower", "wheel_center"),
    },
})

#: Kinematic joint types and their degrees of freedom. ``axis`` is required
#: for revolute, prismatic and universal joints (for a universal joint it is
#: the rod's direction: the joint allows the two rotations across it).
JOINT_TYPES = MappingProxyType({"revolute": 1, "prismatic": 1, "universal": 2, "spherical": 3, "weld": 0})

#: The units every layout must declare: qcar layouts are SI only.
UNITS = MappingProxyType({
    "length": "m", "mass": "kg", "inertia": "kg m^2", "force": "N", "angle": "rad", "time": "s",
})

_MIN_DISTANCE = 1e-6  # m: hardpoints closer than this are the same point
_ASSEMBLY_TOLERANCE = 1e-6  # m: stated link lengths must match their hardpoints


class LayoutError(ValueError):
    """A layout file is malformed. ``path`` and ``field`` say where."""

    def __init__(self, path, field: str, message: str):
        self.path = str(path)
        self.field = field
        super().__init__(f"{self.path}: {field}: {message}")


Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Body:
    """A rigid body: ``mass`` (kg), ``com`` (m) and ``inertia`` (kg m^2) about
    the COM in layout axes, as ``(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)``.

    ``ends`` and ``length`` (m), for a two-ended link, state its length; the
    loader checks that its end hardpoints are that far apart.
    """

    mass: float
    com: Vector
    inertia: tuple[float, float, float, float, float, float]
    ends: tuple[str, str] | None = None
    length: float | None = None

    @property
    def inertia_matrix(self) -> np.ndarray:
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclass(frozen=True)
class Joint:
    """A kinematic joint between ``parent`` and ``child`` at hardpoint ``at``.

    ``axis`` is a pair of hardpoints giving a direction (from the first to the
    second). ``bushing`` names the bushing set that replaces this joint in the
    compliance variant, if any.
    """

    type: str
    parent: str
    child: str
    at: str
    axis: tuple[str, str] | None = None
    bushing: str | None = None


@dataclass(frozen=True)
class Bushing:
    """Linear 6-DOF rubber bushings (as ADAMS' BUSHING), one at each hardpoint
    in ``at``, with the frame's z axis along ``axis``.

    Rates are in the bushing frame: ``translational_stiffness`` (N/m) and
    ``rotational_stiffness`` (N m/rad) as (x, y, z), with damping in N s/m
    and N m s/rad. A rotation the replaced joint allows should have zero
    rate, so that stiff bushings tend to the kinematic joint.
    """

    at: tuple[str, ...]
    axis: tuple[str, str]
    translational_stiffness: Vector
    rotational_stiffness: Vector
    translational_damping: Vector
    rotational_damping: Vector
    source: str


@dataclass(frozen=True)
class Strut:
    """The spring, damper and actuator acting along the prismatic ``joint``
    between the strut's ``upper`` and ``lower`` hardpoints.

    ``spring_stiffness`` (N/m) and ``damping`` (N s/m) act along the strut;
    the spring's preload is solved for at equilibrium.
    """

    joint: str
    upper: str
    lower: str
    spring_stiffness: float
    damping: float


@dataclass(frozen=True)
class Tyre:
    """A vertical linear tyre spring of ``stiffness`` (N/m) under the wheel
    centre of ``body``, at ``radius`` (m) below hardpoint ``wheel_center``."""

    body: str
    wheel_center: str
    radius: float
    stiffness: float


@dataclass(frozen=True)
class Layout:
    """A validated suspension layout (frozen). See :func:`load_layout`."""

    path: str
    template: str
    name: str
    sources: tuple[str, ...]
    frame: str
    hardpoints: Mapping[str, Vector]
    bodies: Mapping[str, Body]
    joints: Mapping[str, Joint]
    bushings: Mapping[str, Bushing]
    strut: Strut
    tyre: Tyre
    component_data: Mapping[str, float]

    def replace(self, **changes) -> "Layout":
        """A copy with some fields changed, validated again.

        Examples
        --------
        >>> import qcar
        >>> layout = qcar.load_layout("coaxial")
        >>> softer = layout.replace(strut=dataclasses.replace(layout.strut, spring_stiffness=3.0e4))
        >>> softer.strut.spring_stiffness
        30000.0
        """
        candidate = dataclasses.replace(self, **changes)
        return _validate(candidate.to_dict(), candidate.path, check_component_data=False)

    def with_hardpoint(self, name: str, xyz) -> "Layout":
        """A copy with hardpoint ``name`` moved to ``xyz`` (m), validated again."""
        if name not in self.hardpoints:
            raise LayoutError(self.path, f"hardpoints.{name}", "no such hardpoint")
        points = dict(self.hardpoints)
        points[name] = tuple(float(v) for v in xyz)
        return self.replace(hardpoints=MappingProxyType(points))

    def with_value(self, path: str, value: float) -> "Layout":
        """A copy with one number changed, validated again.

        Parameters
        ----------
        path : str
            Dotted path into the file's tables, with ``x``, ``y``, ``z`` for
            a hardpoint's coordinates and ``[i]`` for a list entry, e.g.
            ``"hardpoints.strut_lower.y"``, ``"strut.spring_stiffness"``,
            ``"bushings.top_mount.translational_stiffness[2]"``.
        value : float
            In the field's SI unit.

        Examples
        --------
        >>> import qcar
        >>> qcar.load_layout("coaxial").with_value("hardpoints.strut_lower.z", 0.06).hardpoints["strut_lower"]
        (0.0, 0.75, 0.06)
        """
        data = self.to_dict()
        keys = path.replace("[", ".").replace("]", "").split(".")
        if len(keys) == 3 and keys[0] == "hardpoints" and keys[2] in ("x", "y", "z"):
            keys[2] = "xyz".index(keys[2])
        node = data
        for k in keys[:-1]:
            k = int(k) if isinstance(k, str) and k.isdigit() else k
            try:
                node = node[k]
            except (KeyError, IndexError, TypeError):
                raise LayoutError(self.path, path, "no such field") from None
        last = keys[-1]
        last = int(last) if isinstance(last, str) and last.isdigit() else last
        try:
            node[last]
        except (KeyError, IndexError, TypeError):
            raise LayoutError(self.path, path, "no such field") from None
        if isinstance(node[last], (dict, list, str)):
            raise LayoutError(self.path, path, "is not a number")
        node[last] = float(value)
        return _validate(data, self.path, check_component_data=False)

    def point(self, name: str) -> np.ndarray:
        """Hardpoint ``name`` as an array (m)."""
        return np.array(self.hardpoints[name], dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """The layout as the nested mapping a TOML file holds."""
        def table(obj):
            out = {}
            for f in dataclasses.fields(obj):
                value = getattr(obj, f.name)
                if value is not None:
                    out[f.name] = list(value) if isinstance(value, tuple) else value
            return out

        return {
            "template": self.template,
            "name": self.name,
            "sources": list(self.sources),
            "units": dict(UNITS),
            "frame": {"axes": "x forward, y outboard (left wheel), z up", "pose": self.frame},
            "hardpoints": {k: list(v) for k, v in self.hardpoints.items()},
            "bodies": {k: table(b) for k, b in self.bodies.items()},
            "joints": {k: table(j) for k, j in self.joints.items()},
            "bushings": {k: table(b) for k, b in self.bushings.items()},
            "strut": table(self.strut),
            "tyre": table(self.tyre),
            "component_data": dict(self.component_data),
        }


# --- loading -----------------------------------------------------------------


def shipped_layouts() -> list[str]:
    """Names of the layouts shipped with qcar (``qcar/layouts/*.toml``)."""
    folder = resources.files("qcar") / "layouts"
    return sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml"))


def _resolve(path) -> Path:
    candidate = Path(path)
    if candidate.suffix == "" and not candidate.exists():
        shipped = resources.files("qcar") / "layouts" / f"{candidate.name}.toml"
        if shipped.is_file():
            return Path(str(shipped))
    return candidate


def load_layout(path) -> Layout:
    """Load and validate a layout file.

    Parameters
    ----------
    path : str or path-like
        A TOML file, or the name of a shipped layout (``"double_wishbone"``,
        ``"macpherson"``, ``"coaxial"``).

    Returns
    -------
    Layout

    Raises
    ------
    LayoutError
        If the file cannot be read or parsed, or any field is missing,
        unknown, of the wrong type, not finite, non-physical (mass, inertia,
        stiffness) or geometrically impossible (coincident hardpoints, a zero
        axis, a link whose stated length does not fit its hardpoints). The
        message names the file and the field.

    Examples
    --------
    >>> import qcar
    >>> qcar.load_layout("double_wishbone").strut.spring_stiffness
    37278.0
    """
    file = _resolve(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as exc:
        raise LayoutError(file, "(file)", f"cannot be read: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise LayoutError(file, "(file)", f"is not valid TOML: {exc}") from None
    return _validate(data, str(file))


# --- validation ----------------------------------------------------------------


class _Checker:
    def __init__(self, path: str):
        self.path = path

    def fail(self, field: str, message: str):
        raise LayoutError(self.path, field, message)

    def table(self, data, field: str, required: tuple, optional: tuple = ()) -> dict:
        if not isinstance(data, dict):
            self.fail(field, f"expected a table, got {type(data).__name__}")
        unknown = sorted(set(data) - set(required) - set(optional))
        if unknown:
            self.fail(f"{field}.{unknown[0]}" if field else unknown[0],
                      f"unknown key; allowed keys are {sorted(set(required) | set(optional))}")
        for key in required:
            if key not in data:
                self.fail(f"{field}.{key}" if field else key, "missing")
        return data

    def number(self, value, field: str, *, positive=False, non_negative=False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(field, f"expected a number, got {type(value).__name__} {value!r}")
        value = float(value)
        if not math.isfinite(value):
            self.fail(field, f"{value} is not finite")
        if positive and value <= 0:
            self.fail(field, f"{value} must be positive")
        if non_negative and value < 0:
            self.fail(field, f"{value} must not be negative")
        return value

    def vector(self, value, field: str, length: int = 3, **kw) -> tuple:
        if not isinstance(value, list) or len(value) != length:
            self.fail(field, f"expected a list of {length} numbers, got {value!r}")
        return tuple(self.number(v, f"{field}[{i}]", **kw) for i, v in enumerate(value))

    def string(self, value, field: str) -> str:
        if not isinstance(value, str) or not value:
            self.fail(field, f"expected a non-empty string, got {value!r}")
        return value

    def name_in(self, value, field: str, names, kind: str) -> str:
        self.string(value, field)
        if value not in names:
            self.fail(field, f"{value!r} is not a {kind}; known: {sorted(names)}")
        return value


def _validate(data: dict, path: str, check_component_data: bool = True) -> Layout:
    c = _Checker(path)
    c.table(data, "", ("template", "name", "sources", "units", "frame", "hardpoints", "bodies",
                       "joints", "strut", "tyre", "component_data"), ("bushings",))

    template = c.string(data["template"], "template")
    if template not in TEMPLATES:
        c.fail("template", f"{template!r} is not a known template; known: {sorted(TEMPLATES)}")
    name = c.string(data["name"], "name")
    if not isinstance(data["sources"], list) or not data["sources"]:
        c.fail("sources", "expected a non-empty list of citations")
    sources = tuple(c.string(s, f"sources[{i}]") for i, s in enumerate(data["sources"]))

    units = c.table(data["units"], "units", tuple(UNITS))
    for key, unit in UNITS.items():
        if units[key] != unit:
            c.fail(f"units.{key}", f"{units[key]!r} is not supported; qcar layouts are SI ({unit!r})")
    frame = c.table(data["frame"], "frame", ("axes", "pose"))
    if frame["axes"] != "x forward, y outboard (left wheel), z up":
        c.fail("frame.axes", "must be 'x forward, y outboard (left wheel), z up'")
    pose = c.string(frame["pose"], "frame.pose")

    # hardpoints: finite, distinct
    points = data["hardpoints"]
    if not isinstance(points, dict) or not points:
        c.fail("hardpoints", "expected a table of named points")
    hardpoints = {k: c.vector(v, f"hardpoints.{k}") for k, v in points.items()}
    names = list(hardpoints)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if np.linalg.norm(np.subtract(hardpoints[a], hardpoints[b])) < _MIN_DISTANCE:
                c.fail(f"hardpoints.{b}", f"coincides with hardpoints.{a}; give one point one name")
    for required in TEMPLATES[template]["hardpoints"]:
        if required not in hardpoints:
            c.fail(f"hardpoints.{required}", f"missing (the {template} template needs it)")

    bodies = _bodies(c, data["bodies"], hardpoints, template)
    joints = _joints(c, data["joints"], hardpoints, bodies)
    bushings = _bushings(c, data.get("bushings", {}), hardpoints, joints)

    s = c.table(data["strut"], "strut", ("joint", "upper", "lower", "spring_stiffness", "damping"))
    strut = Strut(
        joint=c.name_in(s["joint"], "strut.joint", joints, "joint"),
        upper=c.name_in(s["upper"], "strut.upper", hardpoints, "hardpoint"),
        lower=c.name_in(s["lower"], "strut.lower", hardpoints, "hardpoint"),
        spring_stiffness=c.number(s["spring_stiffness"], "strut.spring_stiffness", positive=True),
        damping=c.number(s["damping"], "strut.damping", non_negative=True),
    )
    if joints[strut.joint].type != "prismatic":
        c.fail("strut.joint", f"{strut.joint!r} must be a prismatic joint, not {joints[strut.joint].type}")

    t = c.table(data["tyre"], "tyre", ("body", "wheel_center", "radius", "stiffness"))
    tyre = Tyre(
        body=c.name_in(t["body"], "tyre.body", bodies, "body"),
        wheel_center=c.name_in(t["wheel_center"], "tyre.wheel_center", hardpoints, "hardpoint"),
        radius=c.number(t["radius"], "tyre.radius", positive=True),
        stiffness=c.number(t["stiffness"], "tyre.stiffness", positive=True),
    )

    cd = c.table(data["component_data"], "component_data", ("ks", "bs", "ms", "mu", "kt"))
    component = {k: c.number(cd[k], f"component_data.{k}", positive=True) for k in ("ks", "bs", "ms", "mu", "kt")}
    layout = Layout(
        path=path, template=template, name=name, sources=sources, frame=pose,
        hardpoints=MappingProxyType(hardpoints), bodies=MappingProxyType(bodies),
        joints=MappingProxyType(joints), bushings=MappingProxyType(bushings),
        strut=strut, tyre=tyre, component_data=MappingProxyType(component),
    )
    if check_component_data:
        _check_component_data(c, layout)
    else:  # a student's edit: component data follow the edited layout
        layout = dataclasses.replace(layout, component_data=MappingProxyType(component_data_of(layout)))
    return layout


def _bodies(c: _Checker, data, hardpoints, template) -> dict[str, Body]:
    if not isinstance(data, dict):
        c.fail("bodies", "expected a table of bodies")
    for required in TEMPLATES[template]["bodies"]:
        if required not in data:
            c.fail(f"bodies.{required}", f"missing (the {template} template needs it)")
    bodies = {}
    for name, b in data.items():
        field = f"bodies.{name}"
        c.table(b, field, ("mass", "com", "inertia"), ("ends", "length"))
        mass = c.number(b["mass"], f"{field}.mass", positive=True)
        com = c.vector(b["com"], f"{field}.com")
        inertia = c.vector(b["inertia"], f"{field}.inertia", length=6)
        body = Body(mass=mass, com=com, inertia=inertia)
        principal = np.linalg.eigvalsh(body.inertia_matrix)
        if principal[0] <= 0:
            c.fail(f"{field}.inertia", f"principal moments {principal.round(6).tolist()} must all be positive")
        i1, i2, i3 = principal
        if i1 + i2 < i3 * (1 - 1e-9):
            c.fail(f"{field}.inertia",
                   f"principal moments {principal.round(6).tolist()} break the triangle inequality "
                   f"({i1:.6g} + {i2:.6g} < {i3:.6g}): no rigid body has this inertia")
        ends = length = None
        if "ends" in b or "length" in b:
            if "ends" not in b or "length" not in b:
                c.fail(f"{field}.{'ends' if 'ends' not in b else 'length'}", "missing: ends and length go together")
            if not isinstance(b["ends"], list) or len(b["ends"]) != 2:
                c.fail(f"{field}.ends", "expected two hardpoint names")
            ends = tuple(c.name_in(e, f"{field}.ends[{i}]", hardpoints, "hardpoint") for i, e in enumerate(b["ends"]))
            length = c.number(b["length"], f"{field}.length", positive=True)
            actual = float(np.linalg.norm(np.subtract(hardpoints[ends[1]], hardpoints[ends[0]])))
            if abs(actual - length) > _ASSEMBLY_TOLERANCE:
                c.fail(f"{field}.length",
                       f"the link is {length:.6g} m long but its ends {ends[0]} and {ends[1]} are "
                       f"{actual:.6g} m apart: it cannot assemble at the design pose")
        bodies[name] = dataclasses.replace(body, ends=ends, length=length)
    return bodies


def _axis(c: _Checker, value, field: str, hardpoints) -> tuple[str, str]:
    if not isinstance(value, list) or len(value) != 2:
        c.fail(field, f"expected two hardpoint names, got {value!r}")
    a, b = (c.name_in(v, f"{field}[{i}]", hardpoints, "hardpoint") for i, v in enumerate(value))
    if np.linalg.norm(np.subtract(hardpoints[b], hardpoints[a])) < _MIN_DISTANCE:
        c.fail(field, f"zero axis: {a} and {b} are the same point")
    return a, b


def _joints(c: _Checker, data, hardpoints, bodies) -> dict[str, Joint]:
    if not isinstance(data, dict) or not data:
        c.fail("joints", "expected a table of joints")
    joints = {}
    for name, j in data.items():
        field = f"joints.{name}"
        c.table(j, field, ("type", "parent", "child", "at"), ("axis", "bushing"))
        kind = c.string(j["type"], f"{field}.type")
        if kind not in JOINT_TYPES:
            c.fail(f"{field}.type", f"{kind!r} is not a joint type; known: {sorted(JOINT_TYPES)}")
        parent = c.name_in(j["parent"], f"{field}.parent", bodies, "body")
        child = c.name_in(j["child"], f"{field}.child", bodies, "body")
        if parent == child:
            c.fail(f"{field}.child", "a joint must connect two different bodies")
        at = c.name_in(j["at"], f"{field}.at", hardpoints, "hardpoint")
        axis = None
        if kind in ("revolute", "prismatic", "universal"):
            if "axis" not in j:
                c.fail(f"{field}.axis", f"missing (a {kind} joint needs an axis)")
            axis = _axis(c, j["axis"], f"{field}.axis", hardpoints)
        elif "axis" in j:
            c.fail(f"{field}.axis", f"a {kind} joint takes no axis")
        bushing = c.string(j["bushing"], f"{field}.bushing") if "bushing" in j else None
        joints[name] = Joint(type=kind, parent=parent, child=child, at=at, axis=axis, bushing=bushing)
    if "chassis" in (j.child for j in joints.values()):
        c.fail("joints", "the chassis is a joint's child; it slides vertically on the ground and is no one's child")
    return joints


def _bushings(c: _Checker, data, hardpoints, joints) -> dict[str, Bushing]:
    if not isinstance(data, dict):
        c.fail("bushings", "expected a table of bushings")
    bushings = {}
    rate_keys = ("translational_stiffness", "rotational_stiffness", "translational_damping", "rotational_damping")
    for name, b in data.items():
        field = f"bushings.{name}"
        c.table(b, field, ("at", "axis", *rate_keys, "source"))
        if not isinstance(b["at"], list) or not b["at"]:
            c.fail(f"{field}.at", "expected a list of hardpoint names")
        at = tuple(c.name_in(p, f"{field}.at[{i}]", hardpoints, "hardpoint") for i, p in enumerate(b["at"]))
        axis = _axis(c, b["axis"], f"{field}.axis", hardpoints)
        rates = {k: c.vector(b[k], f"{field}.{k}", non_negative=True) for k in rate_keys}
        bushings[name] = Bushing(at=at, axis=axis, source=c.string(b["source"], f"{field}.source"), **rates)
    for jname, joint in joints.items():
        if joint.bushing is not None and joint.bushing not in bushings:
            c.fail(f"joints.{jname}.bushing", f"{joint.bushing!r} is not a bushing; known: {sorted(bushings)}")
    return bushings


def component_data_of(layout: Layout) -> dict[str, float]:
    """The two-mass "component data" the way the paper's Section 2.1 builds them.

    ``ks`` and ``bs`` are the strut's own spring and damper rates, ``kt`` the
    tyre rate, ``mu`` the sum of the link masses that move with the wheel
    (every body but the chassis and the strut's upper part) and ``ms`` the
    rest of the quarter-car mass.
    """
    sprung = {"chassis", "strut_upper"}
    mu = sum(b.mass for n, b in layout.bodies.items() if n not in sprung)
    ms = sum(b.mass for n, b in layout.bodies.items() if n in sprung)
    return {"ks": layout.strut.spring_stiffness, "bs": layout.strut.damping, "ms": ms, "mu": mu,
            "kt": layout.tyre.stiffness}


def _check_component_data(c: _Checker, layout: Layout) -> None:
    derived = component_data_of(layout)
    for key, value in derived.items():
        stated = layout.component_data[key]
        if abs(stated - value) > 1e-9 * max(abs(value), 1.0):
            c.fail(f"component_data.{key}",
                   f"states {stated:.10g} but the layout gives {value:.10g} "
                   "(ks, bs: strut; kt: tyre; mu: moving links; ms: chassis and strut upper part)")
