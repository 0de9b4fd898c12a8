"""Compile an engine-neutral :class:`~morphdev.body.Body` into a URDF string.

Every link's inertial frame is its box centre, axis-aligned with the link, carrying the
link's principal moments (``Link.principal_inertia()``: the body's explicit ``inertia`` or
the solid box's), so pybullet's link "centre of mass frame" poses are the box-centre poses a
Trajectory records. Load it with ``URDF_USE_INERTIA_FROM_FILE``, or pybullet recomputes the
inertia from the collision box.
"""
from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

from morphdev.body import Body, Link

# URDF wants a velocity limit where the joint has none. pybullet's motors do not read it
# (measured: the servo's velocity cap is set per motor command, see simulator.py); it is
# written for other tools reading the file.
_VELOCITY_LIMIT = 1000.0


def _v(x) -> str:
    return " ".join(repr(float(c)) for c in x)


def bullet_accepts(moments) -> bool:
    """Whether pybullet's URDF importer keeps these principal moments.

    It replaces by zero a tensor with a negative moment or with one moment larger than the
    other two together (the triangle inequality every rigid body obeys); the authors' scenes
    store such moments.
    """
    a, b, c = (float(m) for m in moments)
    return min(a, b, c) >= 0.0 and a <= b + c and b <= a + c and c <= a + b


def _link_xml(link: Link, loadable: bool) -> str:
    moments = link.principal_inertia()
    if loadable and not bullet_accepts(moments):
        # A placeholder the importer keeps; the loader sets the real moments afterwards.
        moments = link.box_inertia()
    ixx, iyy, izz = (float(i) for i in moments)
    geom = f'<origin xyz="{_v(link.center)}" rpy="0 0 0"/><geometry><box size="{_v(link.size)}"/></geometry>'
    return (
        f"  <link name={quoteattr(link.name)}>\n"
        f'    <inertial><origin xyz="{_v(link.center)}" rpy="0 0 0"/><mass value="{float(link.mass)!r}"/>'
        f'<inertia ixx="{ixx!r}" iyy="{iyy!r}" izz="{izz!r}" ixy="0" ixz="0" iyz="0"/></inertial>\n'
        f"    <visual>{geom}</visual>\n"
        f"    <collision>{geom}</collision>\n"
        f"  </link>\n"
    )


def _velocity_limit(joint) -> float:
    v = float(joint.max_velocity)
    return v if math.isfinite(v) else _VELOCITY_LIMIT


def body_to_urdf(body: Body, loadable: bool = False) -> str:
    """The URDF of ``body`` at zero joint positions (the root frame at the origin).

    Every link carries its ``principal_inertia()``. ``loadable=True`` is the file pybullet
    loads: a link whose moments pybullet's importer would zero (:func:`bullet_accepts`) gets
    its solid box's moments there instead, and the simulator sets the link's own moments
    with ``changeDynamics`` right after loading.
    """
    parts = [f'<?xml version="1.0"?>\n<robot name={quoteattr(body.name)}>\n']
    for link in body.links:
        parts.append(_link_xml(link, loadable))
    for link in body.links[1:]:
        j = link.joint
        assert j is not None and link.parent is not None
        parts.append(
            f"  <joint name={quoteattr(j.name)} type=\"{j.kind}\">\n"
            f"    <parent link={quoteattr(link.parent)}/><child link={quoteattr(link.name)}/>\n"
            f'    <origin xyz="{_v(link.origin)}" rpy="0 0 0"/><axis xyz="{_v(j.axis)}"/>\n'
            f'    <limit lower="{float(j.lower)!r}" upper="{float(j.upper)!r}" '
            f'effort="{float(j.max_effort)!r}" velocity="{_velocity_limit(j)!r}"/>\n'
            f'    <dynamics damping="0" friction="0"/>\n'
            f"  </joint>\n"
        )
    parts.append("</robot>\n")
    return "".join(parts)
