"""ament_python package tanker_common: the node runtime shared by the three node packages."""
from setuptools import find_packages, setup

PACKAGE = 'tanker_common'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Tanker autopilot developers',
    maintainer_email='tanker-autopilot@example.org',
    description='QoS profiles, start-up and executor loop shared by the tanker autopilot nodes.',
    license='Apache-2.0',
)
