# SPDX-License-Identifier: Apache-2.0
# Copyright 2026 The workspace_pf_planner authors
"""The benchmarks' own machinery: OMPL's budget and the independent path check."""

import dataclasses
import os
import sys
import time

import numpy as np
import yaml

from conftest import PANDA_SHARE, PANDA_URDF, REPO_ROOT

sys.path.insert(0, os.path.join(REPO_ROOT, 'benchmarks'))

from run_mbm import IndependentVerifier, OmplRunner  # noqa: E402
from workspace_pf_planner.scene import load_scene  # noqa: E402

CAGE = os.path.join(REPO_ROOT, 'test', 'data', 'cage_scene.yaml')


def _cage():
    scene = dataclasses.replace(load_scene(CAGE), urdf_path=PANDA_URDF,
                                package_paths=(PANDA_SHARE,))
    with open(CAGE, 'r', encoding='utf-8') as stream:
        return scene, yaml.safe_load(stream)


def test_ompl_keeps_to_its_budget_in_a_cage():
    """Show RRTConnect with its simplification ends within its budget where it finds no path.

    The cage goal is out of reach of RRTConnect in a fraction of a second; the run must
    still end at the budget, not after a last simplification or solve step.
    """
    scene, _ = _cage()
    runner = OmplRunner(0.3, 0.02)
    runner.world(scene)  # the robot's geometry is built outside the clock
    began = time.perf_counter()
    result = runner.run(scene)
    wall = time.perf_counter() - began
    assert result['planning_time'] < 0.3 + 0.15
    assert wall < result['planning_time'] + 1.0
    assert result['status'] in ('timeout', 'reached')


def test_independent_forward_kinematics_is_yourdfpys():
    """Show the verifier's own forward kinematics poses every link as yourdfpy does."""
    scene, doc = _cage()
    verifier = IndependentVerifier(PANDA_URDF, [PANDA_SHARE], 0.005)
    rng = np.random.default_rng(0)
    for _ in range(5):
        cfg = {'panda_finger_joint1': 0.03}
        cfg.update({n: rng.uniform(*verifier.checker.limits[n]) for n in scene.joints})
        links = verifier.pose_robot(cfg)
        verifier.checker.set_configuration(cfg)
        for _, link, _, _ in verifier.checker.nodes:
            expected = verifier.checker.robot.get_transform(link, collision_geometry=True)
            np.testing.assert_allclose(links[link], expected, atol=1e-12)


def test_independent_check_finds_the_cage_bar_on_a_straight_path():
    """Show the verifier rejects the straight start-goal motion into the cage, naming a pair.

    The start is free, and the path that stays there passes.
    """
    scene, doc = _cage()
    verifier = IndependentVerifier(PANDA_URDF, [PANDA_SHARE], 0.005)
    names = list(scene.joints)
    start = np.array([doc['start'][n] for n in names])
    goal = np.array([doc['goal'][n] for n in names])
    ok, reason = verifier.verify(doc, names, [start, goal])
    assert not ok and ' hits ' in reason
    still = dict(doc, goal=doc['start'])
    assert verifier.verify(still, names, [start, start]) == (True, '')
