"""Every package.xml declares what its Python code imports, with keys rosdep resolves on Jazzy.

On a full ROS 2 Jazzy install, ``rosdep install --from-paths src --ignore-src`` installs what the
manifests name and ``colcon build`` orders the packages by them; a module that imports a package
its manifest does not name works here (the venv holds everything) and fails there. This test
reads every ``import`` of every module (the lazy ones inside functions too) with ``ast`` and
checks it against the ``package.xml`` of its package.
"""
from __future__ import annotations

import ast
import os
import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / 'src'
PYTHON_PACKAGES = sorted(p.parent.name for p in SRC.glob('*/setup.py'))
PROJECT_PACKAGES = sorted(p.parent.name for p in SRC.glob('*/package.xml'))

#: rosdep keys of the third-party modules the code imports, as ros/rosdistro's rosdep/python.yaml
#: names them (read at commit 000730dc5f916eb05b15d3f183bd1c17bf1b4722): open3d and pybullet have
#: only the pip keys (there is no python3-open3d or python3-pybullet).
ROSDEP_KEYS = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'matplotlib': 'python3-matplotlib',
    'yaml': 'python3-yaml',
    'pytest': 'python3-pytest',
    'open3d': 'python3-open3d-pip',
    'pybullet': 'python3-pybullet-pip',
    'pybullet_data': 'python3-pybullet-pip',  # ships in the pybullet wheel
}

#: Modules with no rosdep key at all (neither python3-<name> nor python3-<name>-pip in
#: rosdep/python.yaml): the README's install section tells a full-install user to pip-install them.
PIP_ONLY = {'rosbags': 'rosbags'}

#: Imports a manifest must not declare, with the reason. perception_node's evaluation programs
#: build scenes with sim_bridge, and sim_bridge exec_depends on perception_node: declaring the
#: reverse makes colcon refuse the workspace ("Unable to order packages topologically:
#: perception_node: ['sim_bridge'] sim_bridge: ['perception_node']", as exec_depend and as
#: test_depend alike). Those imports are lazy (inside functions) and in evaluation/ only.
CYCLE_EXEMPT = {('perception_node', 'sim_bridge')}

#: Declared dependencies no Python import shows, with the reason each is needed.
NOT_IMPORTED = {
    'scene_interfaces': {'rosidl_default_runtime'},  # an interface package's runtime
}


def manifest(pkg: str) -> ET.Element:
    return ET.parse(SRC / pkg / 'package.xml').getroot()


def declared(pkg: str, *tags: str) -> set:
    root = manifest(pkg)
    return {e.text.strip() for tag in tags for e in root.findall(tag)}


def _ament_index_packages() -> set:
    prefixes = [sys.prefix] + os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
    names = set()
    for prefix in filter(None, prefixes):
        index = Path(prefix) / 'share/ament_index/resource_index/packages'
        if index.is_dir():
            names.update(p.name for p in index.iterdir())
    return names


ROS_PACKAGES = _ament_index_packages() | set(PROJECT_PACKAGES)


def imports(path: Path):
    """Yield (top-level module, line, lazy) of every absolute import of a file."""
    tree = ast.parse(path.read_text(encoding='utf-8'), str(path))

    def walk(node, lazy):
        for child in ast.iter_child_nodes(node):
            inner = lazy or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    yield alias.name.split('.')[0], child.lineno, lazy
            elif isinstance(child, ast.ImportFrom) and child.level == 0 and child.module:
                yield child.module.split('.')[0], child.lineno, lazy
            yield from walk(child, inner)

    yield from walk(tree, False)


def _local_modules(folder: Path) -> set:
    """Test helpers imported by name (conftest puts their folders on sys.path)."""
    return {p.stem for d in (folder, REPO / 'tests') for p in d.glob('*.py')}


def requirements(pkg: str, folder: Path):
    """{key: [(file, line, lazy)]} of what the files below folder import from outside pkg.

    The key is the rosdep key (a ROS package's own name), or ``pip:<name>`` for PIP_ONLY.
    """
    needed, unknown = {}, []
    local = _local_modules(folder) if folder.name == 'test' else set()
    for path in sorted(folder.rglob('*.py')):
        for module, line, lazy in imports(path):
            if module == pkg or module in local or module in sys.stdlib_module_names:
                continue
            if module in ROSDEP_KEYS:
                key = ROSDEP_KEYS[module]
            elif module in PIP_ONLY:
                key = 'pip:' + PIP_ONLY[module]
            elif module in ROS_PACKAGES:
                key = module
            else:
                unknown.append(f'{path.relative_to(REPO)}:{line}: {module}')
                continue
            needed.setdefault(key, []).append((path.relative_to(REPO), line, lazy))
    assert not unknown, ('imports of modules with no known rosdep key (add the key rosdep knows '
                         'to ROSDEP_KEYS, or the module to PIP_ONLY): ' + '; '.join(unknown))
    return needed


def _run_closure(pkg: str) -> set:
    """Every project package pkg depends on, directly or not (exec, depend)."""
    seen, todo = set(), [pkg]
    while todo:
        for dep in declared(todo.pop(), 'exec_depend', 'depend') & set(PROJECT_PACKAGES):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


@pytest.mark.parametrize('pkg', PROJECT_PACKAGES)
def test_manifest_is_format_3_and_names_its_build_type(pkg):
    root = manifest(pkg)
    assert root.get('format') == '3', pkg
    assert root.findtext('name') == pkg
    build_type = root.findtext('export/build_type')
    expected = 'ament_python' if pkg in PYTHON_PACKAGES else 'ament_cmake'
    assert build_type == expected, (pkg, build_type)


@pytest.mark.parametrize('pkg', PYTHON_PACKAGES)
def test_every_import_of_the_modules_is_an_exec_depend(pkg):
    exec_deps = declared(pkg, 'exec_depend', 'depend')
    missing = {}
    for key, where in requirements(pkg, SRC / pkg / pkg).items():
        if key.startswith('pip:'):
            continue  # no rosdep key: test_pip_only_modules_are_in_the_readme
        if (pkg, key) in CYCLE_EXEMPT:
            assert key not in exec_deps, f'{pkg} declares {key}: colcon refuses the cycle'
            assert pkg in _run_closure(key), f'{key} no longer depends on {pkg}: declare it'
            eager = [w for w in where if not w[2] or 'evaluation' not in w[0].parts]
            assert not eager, f'{pkg} imports {key} outside evaluation/ or at module level: {eager}'
            continue
        if key not in exec_deps:
            missing[key] = [f'{f}:{line}' for f, line, _ in where]
    assert not missing, f'{pkg}/package.xml lacks <exec_depend> for {missing}'


@pytest.mark.parametrize('pkg', PYTHON_PACKAGES)
def test_every_import_of_the_tests_is_declared(pkg):
    folder = SRC / pkg / 'test'
    if not folder.is_dir():
        pytest.skip(f'{pkg} has no test folder')
    deps = declared(pkg, 'exec_depend', 'depend', 'test_depend')
    missing = {key: [f'{f}:{line}' for f, line, _ in where]
               for key, where in requirements(pkg, folder).items()
               if not key.startswith('pip:') and key not in deps and (pkg, key) not in CYCLE_EXEMPT}
    assert not missing, f'{pkg}/package.xml lacks <test_depend> for {missing}'


@pytest.mark.parametrize('pkg', PYTHON_PACKAGES)
def test_every_declared_dependency_is_used(pkg):
    used = set(requirements(pkg, SRC / pkg / pkg))
    exec_unused = declared(pkg, 'exec_depend', 'depend') - used - NOT_IMPORTED.get(pkg, set())
    assert not exec_unused, f'{pkg} declares exec_depends nothing of it imports: {exec_unused}'
    folder = SRC / pkg / 'test'
    tested = set(requirements(pkg, folder)) if folder.is_dir() else set()
    test_unused = declared(pkg, 'test_depend') - tested
    assert not test_unused, f'{pkg} declares test_depends no test imports: {test_unused}'


@pytest.mark.parametrize('pkg', PROJECT_PACKAGES)
def test_every_key_is_one_rosdep_resolves(pkg):
    known = ROS_PACKAGES | set(ROSDEP_KEYS.values())
    tags = ('buildtool_depend', 'build_depend', 'exec_depend', 'depend', 'test_depend')
    unknown = declared(pkg, *tags) - known
    assert not unknown, f'{pkg}: keys rosdep does not know for Jazzy: {unknown}'


def test_interfaces_declare_every_package_their_definitions_use():
    root = SRC / 'scene_interfaces'
    used = set()
    for path in root.glob('*/*'):
        if path.suffix in ('.msg', '.srv', '.action'):
            used |= set(re.findall(r'^\s*([a-z_][a-z0-9_]*)/[A-Z]\w*', path.read_text(), re.M))
    if any(root.glob('action/*.action')):
        used.add('action_msgs')  # generated actions use action_msgs' GoalInfo and GoalStatus
    assert used <= declared('scene_interfaces', 'depend', 'build_depend'), used


def test_pip_only_modules_are_in_the_readme():
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    used = {key for pkg in PYTHON_PACKAGES for key in requirements(pkg, SRC / pkg / pkg)
            if key.startswith('pip:')}
    assert used, 'PIP_ONLY is stale: no module imports any of it'
    for key in used:
        name = key.split(':', 1)[1]
        assert re.search(rf'pip install[^\n`]*\b{re.escape(name)}\b', readme), (
            f'README.md must tell a full-install user to pip-install {name} (no rosdep key)')
