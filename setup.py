# SPDX-License-Identifier: Apache-2.0
# Copyright 2025 The workspace_pf_planner authors
"""Install the workspace_pf_planner ament_python package."""

from glob import glob
import os

from setuptools import find_packages
from setuptools import setup

package_name = 'workspace_pf_planner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (os.path.join('share', package_name, 'config'),
         sorted(f for f in glob('config/*') if os.path.isfile(f))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Workspacepfplanner maintainers',
    maintainer_email='maintainers@users.noreply.workspacepfplanner.example',
    description='Workspace potential-field motion planner for serial manipulators.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'workspace-pf-plan = workspace_pf_planner.cli:main',
            'planner_node = workspace_pf_planner.ros.node:main',
            'jtc_emulator = workspace_pf_planner.emulator.jtc_node:main',
            'pf_planner_demo = workspace_pf_planner.demo:main',
        ],
    },
)
