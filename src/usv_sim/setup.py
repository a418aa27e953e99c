from glob import glob

from setuptools import find_packages, setup

package_name = 'usv_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    package_data={'usv_sim': ['scenarios/*.yaml', 'foxglove/*.json']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/scenarios', glob('usv_sim/scenarios/*.yaml')),
        ('share/' + package_name + '/foxglove', glob('usv_sim/foxglove/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=False,
    maintainer='USV NGC maintainers',
    maintainer_email='maintainers@usv-ngc.invalid',
    description='Multi-USV simulator, scenarios, batch runner, recorder and analyzer.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'usv-batch = usv_sim.lab.batch:main',
            'usv-analyze = usv_sim.record.analyze:main',
            'usv-params = usv_sim.sim.node_params:main',
            'usv-calibrate = usv_sim.lab.experiments.calibrate:main',
            'usv-prediction-study = usv_sim.lab.experiments.prediction_study:main',
            'usv-characterize = usv_sim.lab.experiments.characterize:main',
            'usv-sea = usv_sim.lab.experiments.sea:main',
            'usv-leaderboard = usv_sim.lab.experiments.leaderboard:main',
            'usv-tune = usv_sim.lab.tuning.cli:main',
            'usv-encounters = usv_sim.lab.encounters.cli:main',
            'sim_node = usv_sim.sim.sim_node:main',
            'recorder_node = usv_sim.record.recorder_node:main',
            'bridge_node = usv_sim.record.bridge_node:main',
        ],
    },
)
