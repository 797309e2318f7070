import xml.etree.ElementTree as ET

import numpy as np
import pytest

from assist_robot.urdf import JOINT_NAMES, MODELS, robot_urdf


@pytest.mark.parametrize('name', MODELS)
def test_tree_world_base_tool0_tcp(name):
    root = ET.fromstring(robot_urdf(name, (0.3, 0.44, 0.3), (0.0, 0.0, 0.5), (0.0, 0.0, 0.1), (3.0, 0, 0)))
    joints = {j.get('name'): j for j in root.findall('joint')}
    parents = {j.find('child').get('link'): j.find('parent').get('link') for j in joints.values()}
    children = set(parents)
    links = {l.get('name') for l in root.findall('link')}
    assert links - children == {'world'}                          # the only root
    wj = [j for j in joints.values() if j.find('parent').get('link') == 'world']
    assert len(wj) == 1 and wj[0].get('type') == 'fixed' and wj[0].find('child').get('link') == 'base_link'
    np.testing.assert_allclose([float(x) for x in wj[0].find('origin').get('xyz').split()], [0.3, 0.44, 0.3])
    np.testing.assert_allclose([float(x) for x in wj[0].find('origin').get('rpy').split()], [0, 0, 0.5])
    assert parents['tcp'] == 'tool0'
    revolute = [j.get('name') for j in root.findall('joint') if j.get('type') == 'revolute']
    assert tuple(revolute) == JOINT_NAMES
    assert 'package://' not in robot_urdf(name)


def test_unknown_model_is_an_error():
    with pytest.raises(ValueError, match='unknown robot model'):
        robot_urdf('ur42')


def test_every_model_built_says_its_generation():
    from assist_common.ur_models import GENERATIONS
    assert set(GENERATIONS) == set(MODELS)
