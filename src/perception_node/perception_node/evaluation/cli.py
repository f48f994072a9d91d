"""Start-up checks of the evaluation programs of every package.

A missing input or an output that cannot be written is refused before the long work starts,
the argparse way: one line naming the option, the path and how to get it, exit code 2. Plain
Python (no ROS), so that every package's programs can share it.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

__all__ = ["SHARED_DATA_HINT", "require_input", "require_shared_data", "prepare_output"]

#: Where the real data sets come from (they are never copied into the repository).
SHARED_DATA_HINT = ("the shared real data sets; see ../shared/data/README.md, or set "
                    "--data-dir / $SHARED_DATA_DIR")


def require_input(parser: argparse.ArgumentParser, option: str, path, how: str) -> Path:
    """Return ``path`` if it exists, else end the program with ``parser.error`` (exit code 2).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The program's parser (its ``error`` prints usage and one line, then exits 2).
    option : str
        The command-line option that named ``path``, e.g. ``"--data"``.
    path : str, Path or None
        File or folder the program reads. ``None``: an optional input not given, nothing to do.
    how : str
        How to get it, e.g. ``"make it with: python -m placing_node.evaluation.build_dataset"``.

    Returns
    -------
    Path or None
        ``path`` as a ``Path``.
    """
    if path is None:
        return None
    path = Path(path)
    if not path.exists():
        parser.error(f"{option} {path}: no such file or folder ({how})")
    return path


def require_shared_data(parser: argparse.ArgumentParser, data_dir, *parts: str) -> Path:
    """Return ``data_dir`` if each of ``parts`` exists below it, else ``parser.error`` (exit 2).

    Parameters
    ----------
    parser : argparse.ArgumentParser
    data_dir : str or Path
        The shared data folder (``--data-dir``).
    *parts : str
        Paths relative to ``data_dir`` the program reads, e.g. ``"utkinect/joints"``.
    """
    data_dir = Path(data_dir)
    for part in parts:
        if not (data_dir / part).exists():
            parser.error(f"--data-dir {data_dir}: no {part} there ({SHARED_DATA_HINT})")
    return data_dir


def prepare_output(parser: argparse.ArgumentParser, option: str, path, folder: bool = False):
    """Create the folder an output goes into and check that it is writable.

    Called before the long work, so that a run does not end, after its work, with
    ``FileNotFoundError`` and lose its result.

    Parameters
    ----------
    parser : argparse.ArgumentParser
    option : str
        The command-line option that named ``path``, e.g. ``"--out"``.
    path : str, Path or None
        The output file (or, with ``folder=True``, the output folder). ``None``: no output,
        nothing to do.
    folder : bool
        ``path`` is itself the folder to create.

    Returns
    -------
    Path or None
        The output, ready to be written once the work is done.
    """
    if path is None:
        return None
    path = Path(path)
    target = path if folder else path.parent
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        parser.error(f"{option} {path}: cannot create the folder {target} "
                     f"({exc.strerror or exc})")
    if not os.access(target, os.W_OK | os.X_OK):
        parser.error(f"{option} {path}: the folder {target} is not writable")
    if not folder and path.is_dir():
        parser.error(f"{option} {path}: is a folder; expected a file name")
    return path
