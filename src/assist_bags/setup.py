from setuptools import find_packages, setup

package_name = 'assist_bags'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['**/*.yaml']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='assist team',
    maintainer_email='assist@example.org',
    description='rosbag2-format MCAP recording and replay: recorder and player nodes, assist bag.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder = assist_bags.recorder_node:main',
            'player = assist_bags.player_node:main',
        ],
    },
)
