"""ament_python package: console scripts land in lib/atb_neck_ros for `ros2 run` under colcon,
and on PATH under pip (the venv's bin, via the entry points)."""

import os
from glob import glob

from setuptools import find_packages, setup

package_name = "atb_neck_ros"
# setup.cfg sends scripts to lib/<pkg>, what `ros2 run` needs under colcon. pip installs use
# the entry points through wheel/egg-link machinery and put the scripts in the venv's bin.
bag_files = [(os.path.join("share", package_name, os.path.dirname(p)), [p])
             for p in glob("bags/**/*", recursive=True) if os.path.isfile(p)]

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    package_data={"atb_neck_ros": ["injury/tolerances.yaml", "design/guidance.yaml",
                                   "design/usaarl_hsm.yaml"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/foxglove", glob("config/foxglove/*.json")),
        ("share/" + package_name + "/config/subjects", glob("config/subjects/*.yaml")),
        ("share/" + package_name + "/config/import", glob("config/import/*.yaml")),
    ] + bag_files,
    install_requires=["setuptools"],
    # optional: `atb-neck import` of ISO-MME / TDMS records, and `atb-neck view` (Foxglove).
    # pyisomme pins numpy 1.26; ./scripts/venv installs it without those pins.
    extras_require={"import": ["pyisomme", "npTDMS"], "foxglove": ["foxglove-sdk"],
                    "dask": ["dask", "distributed"],
                    # GPL-3.0: optional, imported only when corridors are asked for
                    "corridors": ["arcgen-python"]},
    zip_safe=True,
    maintainer="atb_neck_ros developers",
    maintainer_email="atb-neck@example.invalid",
    description="ATB slip-joint head/neck model of a seated pilot, live on ROS 2",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "head_neck_node = atb_neck_ros.ros.node:main",
            "atb-neck = atb_neck_ros.cli:main",
        ],
        # launch-test-style fixtures for users' own tests (atb_neck_ros/testing)
        "pytest11": ["atb_neck_ros = atb_neck_ros.testing.plugin"],
    },
)
