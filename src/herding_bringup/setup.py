from glob import glob

from setuptools import find_packages, setup

package_name = 'herding_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ]
    + [
        ('share/' + package_name + '/' + d, glob(d + '/*'))
        for d in ('config', 'launch', 'rviz')
        if glob(d + '/*')
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Herding by caging maintainers',
    maintainer_email='herding@example.org',
    description=(
        'Bringup for herding by caging: the closed-loop simulation demo, the mission recorder and '
        'escape check, launch files, parameter files and an RViz configuration.'
    ),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'herding_demo = herding_bringup.mission_demo:main',
            'simulation_host = herding_bringup.simulation_host:main',
        ],
    },
)
