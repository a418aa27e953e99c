from glob import glob

from setuptools import find_packages, setup

package_name = 'usv_planner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'usv_planner': ['maps/*.yaml', 'maps/*.png', 'maps/*.md']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/maps',
         glob('usv_planner/maps/*.yaml') + glob('usv_planner/maps/*.png')
         + glob('usv_planner/maps/*.md')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='USV NGC maintainers',
    maintainer_email='maintainers@usv-ngc.invalid',
    description='Layer 1: safety-distance constrained A* on a nav2 harbor map.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'usv-plan = usv_planner.cli:main',
            'planner_node = usv_planner.planner_node:main',
        ],
    },
)
