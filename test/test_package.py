"""Package layout, README and CI stay in step with the code."""

import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from suspension_regen import __version__

ROOT = Path(__file__).resolve().parents[1]


def test_ci_runs_the_readmes_test_command():
    readme = (ROOT / "README.md").read_text()
    commands = re.findall(r"^python3\.11 -m venv .*$", readme, flags=re.MULTILINE)
    assert len(commands) == 2
    test_command = next(c for c in commands if "pytest" in c)
    ci = (ROOT / ".ci" / "run").read_text()
    assert test_command in ci.splitlines()
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" in ci


def test_package_xml_is_an_ament_python_package_with_its_ros_dependencies():
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.findtext("name") == "suspension_regen"
    assert root.findtext("version") == __version__
    assert root.findtext("export/build_type") == "ament_python"
    exec_depends = {e.text for e in root.findall("exec_depend")}
    assert {
        "rclpy",
        "std_msgs",
        "sensor_msgs",
        "geometry_msgs",
        "diagnostic_msgs",
        "rosgraph_msgs",
    } <= exec_depends
    assert (ROOT / "resource" / "suspension_regen").is_file()
    assert f'version="{__version__}"' in (ROOT / "setup.py").read_text()


def test_model_never_imports_ros():
    for path in (ROOT / "suspension_regen" / "model").rglob("*.py"):
        assert not re.search(
            r"^\s*(import|from)\s+(rclpy|rosidl|\w+_msgs)\b", path.read_text(), flags=re.MULTILINE
        ), path


def test_colcon_build_installs_where_ros2_run_looks(tmp_path):
    """colcon (from PyPI) builds the ament_python package: executables in lib/<pkg>, data in
    share/<pkg>.
    """
    source = tmp_path / "src" / "suspension_regen"
    source.mkdir(parents=True)
    for name in ("package.xml", "setup.py", "setup.cfg", "README.md", "requirements.txt"):
        shutil.copy(ROOT / name, source / name)
    for folder in ("suspension_regen", "config", "resource", "launch"):
        shutil.copytree(
            ROOT / folder, source / folder, ignore=shutil.ignore_patterns("__pycache__")
        )
    colcon = Path(sys.executable).with_name("colcon")
    environment = {**os.environ, "AMENT_PREFIX_PATH": sys.prefix}
    done = subprocess.run(
        [str(colcon), "build"],
        cwd=tmp_path,
        check=False,
        capture_output=True,
        text=True,
        timeout=600,
        env=environment,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    install = tmp_path / "install" / "suspension_regen"
    for executable in (
        "suspension-regen",
        "road_profile",
        "quarter_car",
        "linkage_generator",
        "rectifier_supercap",
        "active_controller",
    ):
        assert (install / "lib" / "suspension_regen" / executable).is_file(), executable
    assert (install / "share" / "suspension_regen" / "launch" / "suspension.launch.py").is_file()
    share = install / "share" / "suspension_regen"
    assert (share / "package.xml").is_file()
    assert (share / "config" / "default.yaml").is_file() and (
        share / "config" / "prototype.yaml"
    ).is_file()
    assert (
        install / "share" / "ament_index" / "resource_index" / "packages" / "suspension_regen"
    ).is_file()
