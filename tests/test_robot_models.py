"""Robot models: builders, built-ins and bad input (errors name the field and the value)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import safeplan as sp

TWO_LINK = [
    {
        "a": 0.4,
        "alpha": 0.0,
        "d": 0.0,
        "mass": 2.0,
        "com": [-0.2, 0, 0],
        "inertia": [0.001, 0.03, 0.03],
    },
    {
        "a": 0.3,
        "alpha": 0.0,
        "d": 0.0,
        "mass": 1.0,
        "com": [-0.15, 0, 0],
        "inertia": [0.001, 0.01, 0.01],
    },
]

URDF = """<robot name="two">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.15 0 0"/><mass value="1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="tool"><inertial><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2"/></joint>
  <joint name="flange" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0.3 0 0"/></joint>
</robot>"""


def test_dh_and_urdf_builders_agree_on_a_planar_two_link_arm():
    dh = sp.robots.from_dh(
        TWO_LINK, name="two", inertia_measure="sagittal", sagittal_frame=0, gross_joints=2
    )
    # Without the tool link (0.5 kg), which a tip of l2 would otherwise merge into l2.
    bare = re.sub(r'<link name="tool">.*?</link>', "", URDF, flags=re.S)
    bare = re.sub(r'<joint name="flange".*?</joint>', "", bare, flags=re.S)
    urdf = sp.robots.from_urdf(bare, "base", "l2", gross_joints=2)
    flange = sp.robots.from_urdf(URDF, "base", "tool", gross_joints=2)
    q = np.array([[0.3, -0.7], [1.2, 0.4]])
    # DH frame 2 sits at the end of link 2, where the URDF's fixed flange is.
    np.testing.assert_allclose(dh.tool_position(q), flange.tool_position(q), atol=1e-12)
    np.testing.assert_allclose(dh.base_inertia(q), urdf.base_inertia(q), atol=1e-12)


def test_urdf_fixed_links_merge_into_their_parent_with_combined_mass():
    robot = sp.robots.from_urdf(URDF, "base", "tool", gross_joints=2)
    assert robot.dof == 2
    assert robot.total_mass == pytest.approx(3.5)
    # The tool frame is the fixed child's frame: 0.3 m beyond joint 2 along the link.
    np.testing.assert_allclose(robot.tool_position([0.0, 0.0]), [0.7, 0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    ("q", "field"),
    [([0.1], "q"), ([0.1, math.nan], "q[1]"), ([[0.1, 0.2], [0.3, math.inf]], "q[1][1]")],
)
def test_bad_configurations_raise_naming_the_field(q, field):
    robot = sp.robots.from_urdf(URDF, "base", "l2", gross_joints=2)
    with pytest.raises(sp.SafeplanError) as err:
        robot.center_of_mass(q)
    assert err.value.field == field


def _row(**changes):
    rows = [dict(r) for r in TWO_LINK]
    rows[1].update(changes)
    return rows


@pytest.mark.parametrize(
    ("rows", "field"),
    [
        (_row(mass=-1.0), "links[1] (link2).mass"),
        (_row(mass=0.0), "links[1] (link2).mass"),
        (_row(inertia=[[0.01, 0.002, 0], [0, 0.01, 0], [0, 0, 0.01]]), "links[1] (link2).inertia"),
        (_row(inertia=[0.01, 0.01, -0.01]), "links[1] (link2).inertia"),
        (_row(inertia=[0.001, 0.001, 0.01]), "links[1] (link2).inertia"),  # 1 + 1 < 10
        ([{"a": 0.4, "alpha": 0.0, "mass": 1.0}], "rows[0].d"),
        ([{"a": 0.4, "alpha": 0.0, "d": 0.0}], "rows[0].mass"),
    ],
)
def test_bad_dh_tables_raise_model_errors_naming_the_field(rows, field):
    with pytest.raises(sp.ModelError) as err:
        sp.robots.from_dh(rows)
    assert err.value.field == field
    assert field.split(" ")[0] in str(err.value)


@pytest.mark.parametrize(
    ("xml", "base", "tip", "needle"),
    [
        ("<robot name='x'><link name='a'>", "a", "a", "not well-formed"),
        (URDF, "base", "nowhere", "nowhere"),
        (URDF, "tool", "l2", "no path"),
        (re.sub(r'<link name="tool">.*?</link>', "", URDF, flags=re.S), "base", "l2", "flange"),
        (URDF.replace('<mass value="1"/>', '<mass value="-1"/>'), "base", "l2", "mass"),
    ],
)
def test_bad_urdf_raises_model_errors(xml, base, tip, needle):
    with pytest.raises(sp.ModelError, match=needle):
        sp.robots.from_urdf(xml, base, tip, gross_joints=2)


def test_a_link_without_inertial_is_an_error_unless_massless_links_are_allowed():
    bare = re.sub(r'<link name="tool">.*?</link>', "", URDF, flags=re.S)
    bare = re.sub(r'<joint name="flange".*?</joint>', "", bare, flags=re.S)
    xml = re.sub(r'<link name="l2">.*?</link>', '<link name="l2"/>', bare, flags=re.S)
    with pytest.raises(sp.ModelError, match="inertial"):
        sp.robots.from_urdf(xml, "base", "l2", gross_joints=2)
    robot = sp.robots.from_urdf(xml, "base", "l2", gross_joints=2, allow_massless=True)
    assert robot.link_masses == [2.0, 0.0]


def test_builtins_document_their_masses():
    assert sp.robots.puma560().link_masses == [0.0, 17.4, 4.8, 0.82, 0.34, 0.09]
    crs = sp.robots.crs_a465()
    np.testing.assert_allclose(crs.tool_position(crs.q_home), [0, 0, 1.041], atol=1e-12)
    panda = sp.robots.panda()
    assert panda.dof == 7 and panda.inertia_measure == "max_eigenvalue"
    with pytest.raises(sp.ModelError, match="unknown built-in"):
        sp.robots.builtin("r2d2")
