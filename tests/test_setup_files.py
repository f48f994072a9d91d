"""Every file a package ships is installed by its setup.py, not only found in the source tree.

``bash ros2_ws/setup.sh`` builds with ``--symlink-install``, where a file missing from
``package_data`` or ``data_files`` is still found through the links into ``src/``; a plain
``colcon build`` (the full-install default) copies only what setup.py names. Each setup.py is
run here with ``setuptools.setup`` replaced by a recorder, in its own folder, as colcon runs it.
"""
from __future__ import annotations

import fnmatch
import os
import runpy
from pathlib import Path

import pytest
import setuptools

SRC = Path(__file__).resolve().parents[1] / 'src'
PACKAGES = sorted(p.parent.name for p in SRC.glob('*/setup.py'))
#: Folders beside the Python package whose files are installed to share/<pkg>/<folder>.
SHARED = ('config', 'launch', 'models', 'resource')


def setup_arguments(pkg: str) -> dict:
    recorded = {}
    cwd = os.getcwd()
    real = setuptools.setup
    setuptools.setup = lambda **kwargs: recorded.update(kwargs)
    try:
        os.chdir(SRC / pkg)
        runpy.run_path('setup.py', run_name='__main__')
    finally:
        setuptools.setup = real
        os.chdir(cwd)
    return recorded


@pytest.mark.parametrize('pkg', PACKAGES)
def test_setup_installs_the_package_data_its_modules_load(pkg):
    arguments = setup_arguments(pkg)
    patterns = arguments.get('package_data', {}).get(pkg, [])
    root = SRC / pkg / pkg
    shipped = [p.relative_to(root).as_posix() for p in root.rglob('*')
               if p.is_file() and p.suffix not in ('.py', '.pyc') and '__pycache__' not in p.parts]
    missing = [f for f in shipped if not any(fnmatch.fnmatch(f, pat) for pat in patterns)]
    assert not missing, f'{pkg}: not in package_data, so not installed by colcon build: {missing}'


@pytest.mark.parametrize('pkg', PACKAGES)
def test_setup_installs_the_share_files_and_the_ros2_run_layout(pkg):
    arguments = setup_arguments(pkg)
    installed = {(dest, Path(f).as_posix()) for dest, files in arguments['data_files']
                 for f in files}
    assert ('share/ament_index/resource_index/packages', f'resource/{pkg}') in installed
    assert (f'share/{pkg}', 'package.xml') in installed
    for folder in SHARED[:-1]:
        for path in sorted((SRC / pkg / folder).glob('*')):
            entry = (f'share/{pkg}/{folder}', f'{folder}/{path.name}')
            assert entry in installed, f'{pkg}: {path.relative_to(SRC)} is not installed'
    cfg = (SRC / pkg / 'setup.cfg').read_text()
    assert f'script_dir=$base/lib/{pkg}' in cfg.replace(' ', '')
    assert f'install_scripts=$base/lib/{pkg}' in cfg.replace(' ', '')
    scripts = arguments['entry_points']['console_scripts']
    assert any(s.split('=')[0].strip() == pkg for s in scripts), f'no {pkg} executable'
