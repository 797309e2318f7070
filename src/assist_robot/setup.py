from glob import glob

from setuptools import find_packages, setup

package_name = 'assist_robot'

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
    description='UR arm models, Pinocchio inverse kinematics and a mock UR driver.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ik_node = assist_robot.ik_node:main',
            'ur_mock = assist_robot.ur_mock_node:main',
        ],
    },
)
