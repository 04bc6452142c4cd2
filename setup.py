"""
Setup script of the escooter_stability ROS 2 package (ament_python).

Used both by ``colcon build`` on a ROS 2 Jazzy install and by ``pip`` (see the
Makefile). ``install_requires`` names only the PyPI-installable run-time
dependencies (sympy is for ``make generate`` and the tests only): the ROS
packages come from the ROS install (package.xml) or, for the virtualenv
set-up, from the pinned wheels in requirements.txt.
"""

from glob import glob
import os

from setuptools import find_packages
from setuptools import setup

package_name = 'escooter_stability'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    package_data={
        package_name: ['*.json', '*.yaml', '**/*.json', '**/*.yaml', 'rider/data/*'],
    },
    data_files=[
        ('share/ament_index/resource_index/packages',
            ['resource/' + package_name]),
        (os.path.join('share', package_name), ['package.xml']),
        (os.path.join('share', package_name, 'config'), glob('config/*.yaml')),
        (os.path.join('share', package_name, 'config', 'presets'),
            glob('config/presets/*.yaml')),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.py')),
        # The bundled yeadon rider and its BSD license, also inside the package.
        (os.path.join('share', package_name, 'riders'),
            glob(os.path.join(package_name, 'rider', 'data', '*'))),
    ],
    install_requires=['numpy', 'scipy', 'yeadon'],
    extras_require={'plot': ['matplotlib'],
                    'explore': ['dask', 'distributed', 'pandas', 'pyarrow']},
    zip_safe=True,
    maintainer='escooter_stability maintainers',
    maintainer_email='maintainers@users.noreply.escooterstability.example',
    description='Linear stability analysis of an e-scooter multibody model '
                '(ROS 2 node and command line tool)',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'stability_node = escooter_stability.ros.stability_node:main',
            'simulator_node = escooter_stability.ros.simulator_node:main',
            'escooter-stability = escooter_stability.cli:main',
        ],
    },
)
