from setuptools import find_packages, setup

package_name = 'usv_guidance'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='USV NGC maintainers',
    maintainer_email='maintainers@usv-ngc.invalid',
    description='Layer 2: AW and EAW weighted potential-field guidance.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'guidance_node = usv_guidance.guidance_node:main',
        ],
    },
)
