"""ament_python package tanker_sim: tanker model core, plant node, recorder and replay."""
import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'tanker_sim'
HERE = os.path.dirname(os.path.abspath(__file__))
# Scenario files live in the repository's top-level config/ so that people find them there;
# paths are given relative to this file's folder, as setuptools wants.
SCENARIOS = sorted(os.path.relpath(p, HERE) for p in glob.glob(
    os.path.join(HERE, '..', '..', 'config', 'scenarios', '*.yaml')))

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config/scenarios', SCENARIOS),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Tanker autopilot developers',
    maintainer_email='tanker-autopilot@example.org',
    description='ESSO 190 000 dwt tanker model, plant node, MCAP recorder and replay.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'tanker_sim = tanker_sim.plant_node:main',
            'recorder = tanker_sim.recorder_node:main',
            'replay = tanker_sim.replay_node:main',
        ],
    },
)
