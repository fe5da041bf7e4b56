"""ament_python package definition: installs the library, the console scripts and share/ data."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "suspension_regen"
RUNTIME_REQUIREMENTS = [
    "ros-jazzy-rclpy[fastrtps]>=7.1",
    "ros-jazzy-common-interfaces>=5.3",
    "numpy>=2.0",
    "scipy>=1.13",
    "PyYAML>=6.0",
    "tqdm>=4.60",
    "matplotlib>=3.8",
    "mcap>=1.1",
    "mcap-ros2-support>=0.5",
    "numba>=0.60",
    "dask>=2024.1",
    "distributed>=2024.1",
    "optuna>=3.5",
    "foxglove-sdk>=0.30,<0.31",
]
"""What the package imports when it runs (``requirements.txt`` pins the versions a set-up of
this repository uses, with the test and lint tools; a ROS install's colcon build reads neither)."""

setup(
    name=PACKAGE,
    version="0.1.0",
    description="Energy-regenerating vehicle suspension simulated as a ROS 2 node graph",
    license="Apache-2.0",
    python_requires=">=3.11",
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    package_data={f"{PACKAGE}.data": ["*.csv", "*.xml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/config/studies", glob("config/studies/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.py")),
        (f"share/{PACKAGE}/foxglove", glob("foxglove/*.json")),
    ],
    install_requires=RUNTIME_REQUIREMENTS,
    zip_safe=False,
    entry_points={
        "console_scripts": [
            "suspension-regen = suspension_regen.console:console_main",
            "road_profile = suspension_regen.nodes.road_profile:main",
            "quarter_car = suspension_regen.nodes.quarter_car:main",
            "linkage_generator = suspension_regen.nodes.linkage_generator:main",
            "rectifier_supercap = suspension_regen.nodes.rectifier_supercap:main",
            "active_controller = suspension_regen.nodes.active_controller:main",
            "full_car = suspension_regen.nodes.full_car:main",
            "shared_bus = suspension_regen.nodes.shared_bus:main",
            "foxglove_bridge = suspension_regen.nodes.foxglove_bridge:main",
        ],
    },
)
