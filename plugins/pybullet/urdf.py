"""Compile an engine-neutral :class:`~morphdev.body.Body` into a URDF string.

Every link's inertial frame is its box centre (with the box's own inertia), so pybullet's
link "centre of mass frame" poses are the box-centre poses a Trajectory records.
"""
from __future__ import annotations

from xml.sax.saxutils import quoteattr

from morphdev.body import Body, Link

# URDF wants a velocity limit; pybullet may use it to cap position-servo speed, so make it
# large enough never to bind (the effort cap is what limits the paper's servos).
_VELOCITY_LIMIT = 1000.0


def _v(x) -> str:
    return " ".join(repr(float(c)) for c in x)


def box_inertia(link: Link) -> tuple[float, float, float]:
    """Diagonal inertia (ixx, iyy, izz) of a uniform box about its centre."""
    sx, sy, sz = link.size
    m = link.mass
    return (m * (sy * sy + sz * sz) / 12.0, m * (sx * sx + sz * sz) / 12.0, m * (sx * sx + sy * sy) / 12.0)


def _link_xml(link: Link) -> str:
    ixx, iyy, izz = box_inertia(link)
    geom = f'<origin xyz="{_v(link.center)}" rpy="0 0 0"/><geometry><box size="{_v(link.size)}"/></geometry>'
    return (
        f"  <link name={quoteattr(link.name)}>\n"
        f'    <inertial><origin xyz="{_v(link.center)}" rpy="0 0 0"/><mass value="{float(link.mass)!r}"/>'
        f'<inertia ixx="{ixx!r}" iyy="{iyy!r}" izz="{izz!r}" ixy="0" ixz="0" iyz="0"/></inertial>\n'
        f"    <visual>{geom}</visual>\n"
        f"    <collision>{geom}</collision>\n"
        f"  </link>\n"
    )


def body_to_urdf(body: Body) -> str:
    """The URDF of ``body`` at zero joint positions (the root frame at the origin)."""
    parts = [f'<?xml version="1.0"?>\n<robot name={quoteattr(body.name)}>\n']
    for link in body.links:
        parts.append(_link_xml(link))
    for link in body.links[1:]:
        j = link.joint
        assert j is not None and link.parent is not None
        parts.append(
            f"  <joint name={quoteattr(j.name)} type=\"{j.kind}\">\n"
            f"    <parent link={quoteattr(link.parent)}/><child link={quoteattr(link.name)}/>\n"
            f'    <origin xyz="{_v(link.origin)}" rpy="0 0 0"/><axis xyz="{_v(j.axis)}"/>\n'
            f'    <limit lower="{float(j.lower)!r}" upper="{float(j.upper)!r}" '
            f'effort="{float(j.max_effort)!r}" velocity="{_VELOCITY_LIMIT!r}"/>\n'
            f'    <dynamics damping="0" friction="0"/>\n'
            f"  </joint>\n"
        )
    parts.append("</robot>\n")
    return "".join(parts)
