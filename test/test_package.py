"""Package layout, README and CI stay in step with the code."""

import ast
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
    assert f"{test_command} || exit 1" in ci.splitlines()  # any failing step fails the run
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


LAYERS = (
    ("model",),
    ("__init__", "errors", "interrupts", "progress", "files", "collection"),
    ("config",),
    ("recording",),
    ("blocks", "trace_columns"),
    ("metrics", "bench_rig"),
    ("simulation", "identify", "plots"),
    ("vehicle", "ride", "convergence"),
    ("nodes",),
    ("graph",),
    ("tools", "studies", "reference"),
    ("cli",),
    ("console",),
)
"""The package's layers from the bottom up (a module or subpackage of ``suspension_regen`` each):
the physics; what everything shares; configuration; the bag format; the blocks and the offline
runners with their metrics; the nodes; the graph that launches them; the tools over recordings
and the studies; the command line."""


def _part_of(module):
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path):
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module == "suspension_regen":
            yield from ("__init__" if a.name == "__version__" else a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith(
            "suspension_regen."
        ):
            yield _part_of(node.module)
        elif isinstance(node, ast.Import):
            yield from (
                _part_of(a.name) for a in node.names if a.name.startswith("suspension_regen.")
            )


def test_every_import_points_down_the_layers():
    """A module imports only from its own layer or those below it (imports inside functions
    included): no arrow runs back up, so no circle can form across layers."""
    layer = {part: height for height, parts in enumerate(LAYERS) for part in parts}
    package = ROOT / "suspension_regen"
    found = {
        p.stem if p.parent == package else p.relative_to(package).parts[0]
        for p in package.rglob("*.py")
    }
    assert found - {"data"} <= set(layer), f"modules without a layer: {found - set(layer)}"
    upward = [
        f"{path.relative_to(ROOT)} imports {imported}"
        for path in package.rglob("*.py")
        for imported in _imports(path)
        if layer[imported]
        > layer[path.stem if path.parent == package else path.relative_to(package).parts[0]]
    ]
    assert upward == []


def test_each_packages_all_names_every_module_it_holds():
    """A package whose ``__init__`` only names its modules (imports nothing) names all of them."""
    for package in (ROOT / "suspension_regen").rglob("__init__.py"):
        tree = ast.parse(package.read_text())
        if any(isinstance(node, ast.Import | ast.ImportFrom) for node in tree.body):
            continue
        namespace: dict = {}
        exec(compile(tree, str(package), "exec"), namespace)
        held = {
            p.stem if p.suffix == ".py" else p.name
            for p in package.parent.iterdir()
            if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()
        }
        if "__all__" in namespace:
            assert held <= set(namespace["__all__"]), (package, held - set(namespace["__all__"]))


def _requirement_name(text):
    return re.split(r"[\[<>=!~; ]", text, maxsplit=1)[0].lower().replace("_", "-")


def test_the_package_requires_every_distribution_it_imports():
    """``pip install .`` into a fresh venv brings everything the package imports: each third-party
    module it imports comes from a distribution ``setup.py`` requires, directly or through one."""
    import importlib.metadata as metadata

    setup_tree = ast.parse((ROOT / "setup.py").read_text())
    declared = next(
        ast.literal_eval(node.value)
        for node in setup_tree.body
        if isinstance(node, ast.Assign) and ast.unparse(node.targets[0]) == "RUNTIME_REQUIREMENTS"
    )
    reached, pending = set(), [_requirement_name(text) for text in declared]
    while pending:
        name = pending.pop()
        if name in reached:
            continue
        reached.add(name)
        try:
            requires = metadata.requires(name) or []
        except metadata.PackageNotFoundError:  # a requirement of another platform's (colorama)
            continue
        pending += [_requirement_name(r) for r in requires if "extra ==" not in r]
    imported = set()
    for path in (ROOT / "suspension_regen").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imported |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    providers = metadata.packages_distributions()
    third_party = {name for name in imported if name in providers and name != "suspension_regen"}
    missing = {
        name: providers[name]
        for name in third_party
        if not any(_requirement_name(d) in reached for d in providers[name])
    }
    assert missing == {}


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


def _has_logic(path):
    """Whether a module defines a function or method (not only declarations: tables of keys,
    error types)."""
    return any(
        isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        for node in ast.walk(ast.parse(path.read_text()))
    )


def test_every_module_with_logic_has_a_test_module_of_its_name():
    """``test/`` mirrors the package: ``suspension_regen/a/b.py`` is tested in ``test/a/test_b.py``
    (the validation suites that cross blocks stand beside them at the top of ``test/``)."""
    package = ROOT / "suspension_regen"
    missing = [
        str(path.relative_to(package))
        for path in sorted(package.rglob("*.py"))
        if path.name not in ("__init__.py", "__main__.py")
        and _has_logic(path)
        and not (ROOT / "test" / path.relative_to(package).parent / f"test_{path.name}").is_file()
    ]
    assert missing == []
