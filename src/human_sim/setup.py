from glob import glob

from setuptools import find_packages, setup

package_name = 'human_sim'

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
    description='The simulated person: head, torso, hands and arm poses for every thesis scenario, true and as measured.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'human_sim = human_sim.human_sim_node:main',
        ],
    },
)
