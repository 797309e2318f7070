from glob import glob

from setuptools import find_packages, setup

package_name = 'assist_mpc'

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
    description='Sloshing-aware model predictive control for carrying a glass of water.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'slosh_mpc = assist_mpc.slosh_mpc_node:main',
            'glass_plant = assist_mpc.glass_plant_node:main',
        ],
    },
)
