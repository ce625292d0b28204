from glob import glob

from setuptools import find_packages, setup

package_name = 'herding_common'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ]
    + [('share/' + package_name + '/' + d, glob(d + '/*')) for d in () if glob(d + '/*')],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='Herding by caging maintainers',
    maintainer_email='herding@example.org',
    description=(
        'Runtime shared by every herding node: the node runner, QoS profiles, mission phases, the '
        'motion-capture pose watchdog and the phase expiry. Light enough for a Raspberry Pi.'
    ),
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [],
    },
)
