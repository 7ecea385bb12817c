"""ament_python package fuzzy_autopilot: Mamdani engine, paper controller, PID baseline, node."""
import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'fuzzy_autopilot'
HERE = os.path.dirname(os.path.abspath(__file__))
# Controller files (YAML and MATLAB .fis) live in the repository's top-level config/controllers.
CONTROLLERS = sorted(os.path.relpath(p, HERE) for ext in ('*.yaml', '*.fis') for p in glob.glob(
    os.path.join(HERE, '..', '..', 'config', 'controllers', ext)))

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config/controllers', CONTROLLERS),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Tanker autopilot developers',
    maintainer_email='tanker-autopilot@example.org',
    description='Mamdani fuzzy heading autopilot and a PID baseline for the ESSO tanker.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'fuzzy_autopilot = fuzzy_autopilot.autopilot_node:main',
        ],
    },
)
