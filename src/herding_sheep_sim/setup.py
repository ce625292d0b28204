from glob import glob

from setuptools import find_packages, setup

package_name = 'herding_sheep_sim'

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
        for d in ('config', 'maps')
        if glob(d + '/*')
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Herding by caging maintainers',
    maintainer_email='herding@example.org',
    description=(
        'Sheep behaviour models (repulsion, wander, escape) and the simulated world that stands '
        'in for the robots and the motion-capture system.'
    ),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'simulated_world = herding_sheep_sim.world_node:main',
            'sheep = herding_sheep_sim.sheep_node:main',
        ],
    },
)
