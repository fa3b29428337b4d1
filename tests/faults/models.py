"""Small arm model files for the fault cases: a URDF and an MJCF of seven links on six hinges, each with one
fault switched on."""

from __future__ import annotations

INERTIAL = ('<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
            "</inertial>")


def urdf(cycle: bool = False, missing_link: bool = False, origin: str = "0 0 0.1", mesh: str | None = None,
         no_inertia: bool = False) -> str:
    """A six-joint URDF up to ``tool0``: joints in a ``cycle``, a ``missing_link``, joint j2's ``origin xyz``,
    a visual ``mesh`` on link l2, link l3 with ``no_inertia``."""
    out = ['<robot name="toy">']
    for i in range(7):
        if missing_link and i == 4:
            continue
        visual = f'<visual><geometry><mesh filename="{mesh}"/></geometry></visual>' if mesh and i == 2 else ""
        out.append(f'<link name="l{i}">{"" if no_inertia and i == 3 else INERTIAL}{visual}</link>')
    out.append('<link name="tool0"/>')
    for i in range(6):
        out.append(f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
                   f'<origin xyz="{origin if i == 2 else "0 0 0.1"}" rpy="0 0 0"/><axis xyz="0 0 1"/>'
                   '<limit lower="-3" upper="3" effort="100" velocity="2"/></joint>')
    out.append('<joint name="flange" type="fixed"><parent link="l6"/><child link="tool0"/></joint>')
    if cycle:
        out.append('<joint name="back" type="fixed"><parent link="l6"/><child link="l0"/></joint>')
    return "\n".join([*out, "</robot>"])


def mjcf(no_inertia: bool = False, mesh: str | None = None) -> str:
    """A six-hinge MJCF up to body ``tool0``: body b3 with ``no_inertia`` (no geom, no inertial), an asset
    ``mesh`` used by b2."""
    asset = f'<asset><mesh name="m" file="{mesh}"/></asset>' if mesh else ""
    body = "{}"
    for i in range(6):
        geom = "" if no_inertia and i == 3 else '<geom type="capsule" size="0.03" fromto="0 0 0 0 0 0.1"/>'
        geom += '<geom type="mesh" mesh="m"/>' if mesh and i == 2 else ""
        body = body.format(f'<body name="b{i}" pos="0 0 0.1"><joint name="j{i}" axis="0 1 0" range="-3 3"/>'
                           f'{geom}{{}}</body>')
    body = body.format('<body name="tool0" pos="0 0 0.1"/>')
    actuators = "".join(f'<velocity joint="j{i}" ctrlrange="-2 2"/>' for i in range(6))
    return f'<mujoco model="toy">{asset}<worldbody>{body}</worldbody><actuator>{actuators}</actuator></mujoco>'
