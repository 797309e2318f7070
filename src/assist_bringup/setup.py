from glob import glob

from setuptools import find_packages, setup

package_name = 'assist_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['**/*.yaml', '**/*.urdf']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='assist team',
    maintainer_email='assist@example.org',
    description='Task graphs, scenario parameters, bag recording and replay, and the assist command.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = assist_bags.recorder_node:main',
            'player = assist_bags.player_node:main',
            'assist = assist_bringup.cli:main',
        ],
    },
)
