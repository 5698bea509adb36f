"""The URDF check of the 3D plant (components/spatial/urdf.py): what it accepts, which chain is which arm, and
one test per refusal, each naming the file and the link, joint or parameter at fault."""
import copy
from pathlib import Path
import xml.etree.ElementTree as ET

import pytest

from components.errors import ConfigurationError
from components.spatial.urdf import read_robot, resolve_urdf

ROBOTS = Path(__file__).resolve().parents[2] / "components" / "spatial" / "robots"
SERVICER = ROBOTS / "servicer.urdf"


def edited(tmp_path, edit, source=SERVICER):
    """A copy of `source` changed by `edit(root element)`, written to tmp_path/robot.urdf."""
    tree = ET.parse(source)
    edit(tree.getroot())
    path = tmp_path / "robot.urdf"
    tree.write(path)
    return path


def element(root, tag, name):
    return next(e for e in root.findall(tag) if e.get("name") == name)


def test_the_shipped_robots_read_as_two_arms():
    servicer = read_robot(SERVICER, ("arm1_tool", "arm2_tool"))
    assert servicer.root == "base"
    assert [arm.joints for arm in servicer.arms] == [tuple(f"arm{a}_joint{k}" for k in range(1, 8)) for a in (1, 2)]
    assert [arm.tool for arm in servicer.arms] == ["arm1_tool", "arm2_tool"]
    planar = read_robot(ROBOTS / "zhao_planar.urdf", ("arm1_tool", "arm2_tool"))
    assert [len(arm.joints) for arm in planar.arms] == [3, 3]


def test_the_chain_carrying_tool1_is_arm1_and_empty_tools_mean_file_order():
    swapped = read_robot(SERVICER, ("arm2_tool", "arm1_tool"))
    assert swapped.arms[0].joints[0] == "arm2_joint1" and swapped.arms[0].tool == "arm2_tool"
    default = read_robot(SERVICER, ("", ""))
    assert default.arms[0].joints[0] == "arm1_joint1" and default.arms[0].tool == "arm1_link7"   # last joint's child


def test_a_relative_path_is_taken_from_the_resources_folder(tmp_path):
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "r.urdf").write_text(SERVICER.read_text())
    assert resolve_urdf("robots/r.urdf", tmp_path) == tmp_path / "robots" / "r.urdf"
    with pytest.raises(ConfigurationError, match=r"robot.urdf = 'robots/s.urdf': no such file .* \(relative paths are taken"):
        resolve_urdf("robots/s.urdf", tmp_path)


def _continuous(root):
    element(root, "joint", "arm2_joint5").set("type", "continuous")


def _floating(root):
    element(root, "joint", "arm1_joint1").set("type", "floating")


def _zero_mass(root):
    element(root, "link", "arm1_link3").find("inertial/mass").set("value", "0")


def _triangle(root):
    element(root, "link", "arm1_link2").find("inertial/inertia").set("izz", "5")


def _negative_moment(root):
    element(root, "link", "base").find("inertial/inertia").set("iyy", "-1")


def _branch(root):
    """A second revolute joint on arm1_link4 (the elbow): arm 1 is no longer one chain."""
    joint = copy.deepcopy(element(root, "joint", "arm1_joint5"))
    joint.set("name", "arm1_extra")
    joint.find("child").set("link", "arm1_extra_link")
    link = copy.deepcopy(element(root, "link", "arm1_link5"))
    link.set("name", "arm1_extra_link")
    root.extend([joint, link])


def _eight_joints(root):
    joint = copy.deepcopy(element(root, "joint", "arm2_joint7"))
    joint.set("name", "arm2_joint8")
    joint.find("parent").set("link", "arm2_link7")
    joint.find("child").set("link", "arm2_link8")
    link = copy.deepcopy(element(root, "link", "arm2_link7"))
    link.set("name", "arm2_link8")
    element(root, "joint", "arm2_tool_joint").find("parent").set("link", "arm2_link8")
    root.extend([joint, link])


def _zero_axis(root):
    element(root, "joint", "arm1_joint2").find("axis").set("xyz", "0 0 0")


def _unknown_link(root):
    element(root, "joint", "arm2_joint3").find("child").set("link", "nowhere")


def _two_roots(root):
    root.append(ET.Element("link", name="loose"))


def _two_parents(root):
    joint = copy.deepcopy(element(root, "joint", "arm1_tool_joint"))
    joint.set("name", "second_parent")
    joint.find("parent").set("link", "base")
    root.append(joint)


def _one_arm(root):
    for joint in [j for j in root.findall("joint") if j.get("name").startswith("arm2")]:
        root.remove(joint)
    for link in [k for k in root.findall("link") if k.get("name").startswith("arm2")]:
        root.remove(link)


REFUSED = {   # name: (edit, tools, fragments the message must contain besides the file)
    "continuous joint": (_continuous, ["joint 'arm2_joint5'", "'continuous'", "use type=\"revolute\""]),
    "floating joint": (_floating, ["joint 'arm1_joint1'", "'floating'"]),
    "zero mass": (_zero_mass, ["link 'arm1_link3'", "mass 0.0"]),
    "triangle inequality": (_triangle, ["link 'arm1_link2'", "principal moments"]),
    "negative moment": (_negative_moment, ["link 'base'", "principal moments"]),
    "branching arm": (_branch, ["branches after joint 'arm1_joint4'", "'arm1_joint5'", "'arm1_extra'"]),
    "eight joints": (_eight_joints, ["arm starting at joint 'arm2_joint1' has 8 revolute joints"]),
    "zero axis": (_zero_axis, ["joint 'arm1_joint2' has axis '0 0 0'"]),
    "unknown link": (_unknown_link, ["joint 'arm2_joint3' names child link 'nowhere'"]),
    "two roots": (_two_roots, ["2 links without a parent joint", "base", "loose"]),
    "two parents": (_two_parents, ["link 'arm1_tool' is the child of two joints"]),
    "one arm": (_one_arm, ["carries 1 chains", "'arm1_joint1'", "exactly two arms"]),
}


@pytest.mark.parametrize("case", REFUSED)
def test_a_robot_the_plant_cannot_simulate_is_refused_naming_file_and_culprit(tmp_path, case):
    edit, fragments = REFUSED[case]
    path = edited(tmp_path, edit)
    with pytest.raises(ConfigurationError) as caught:
        read_robot(path, ("", ""))
    message = str(caught.value)
    assert message.startswith(f"robot.urdf: {path}") and all(f in message for f in fragments), message


def test_not_xml_and_not_urdf_are_refused(tmp_path):
    garbled = tmp_path / "garbled.urdf"
    garbled.write_text("<robot name='x'><link name='base'></robot>")
    with pytest.raises(ConfigurationError, match=r"garbled.urdf is not well-formed XML \(mismatched tag: line 1"):
        read_robot(garbled)
    sdf = tmp_path / "model.sdf"
    sdf.write_text("<sdf version='1.6'><model name='m'/></sdf>")
    with pytest.raises(ConfigurationError, match=r"model.sdf is not a URDF file \(root element <sdf>"):
        read_robot(sdf)


def test_massless_frames_fixed_to_links_are_accepted(tmp_path):
    """A sensor frame without <inertial> fixed to the base, and the tool frames: frames, not bodies."""
    def add_frame(root):
        root.append(ET.fromstring('<joint name="camera_joint" type="fixed"><parent link="base"/><child link="camera"/>'
                                  '<origin xyz="0.7 0 0.5" rpy="0 0 0"/></joint>'))
        root.append(ET.Element("link", name="camera"))
    robot = read_robot(edited(tmp_path, add_frame), ("arm1_tool", "arm2_tool"))
    assert len(robot.arms[0].joints) == 7


@pytest.mark.parametrize("tools, fragments", [
    (("arm1_tool", ""), ["robot.tool1 = 'arm1_tool', robot.tool2 = ''", "name both tool links"]),
    (("base", "arm2_tool"), ["robot.tool1 = 'base'", "carried by the last joint of an arm"]),
    (("arm1_link6", "arm2_tool"), ["robot.tool1 = 'arm1_link6'"]),   # moved by joint 6, not by the last joint
    (("arm2_link7", "arm2_tool"), ["are on the same arm", "'arm2_joint7'"]),
])
def test_tool_links_must_be_carried_by_the_last_joints_of_two_arms(tools, fragments):
    with pytest.raises(ConfigurationError) as caught:
        read_robot(SERVICER, tools)
    assert all(f in str(caught.value) for f in fragments), str(caught.value)
