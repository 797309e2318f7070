from setuptools import find_packages, setup

package_name = 'assist_common'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={package_name: ['**/*.yaml', '**/*.xml']},
    include_package_data=True,
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='assist team',
    maintainer_email='assist@example.org',
    description='The bottom floor: scenario parameters, metric keys, QoS, message checks and the node kit.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [],
    },
)
