"""Where the shared real data sets live (never copied into the repository)."""
from __future__ import annotations

import os
from pathlib import Path

__all__ = ["CAD120_BOXES", "UTKINECT_LABELS", "default_data_dir"]

#: The files of the shared data folder the programs read, relative to it (its README).
UTKINECT_LABELS = "utkinect/joints/actionLabel_modified.txt"
CAD120_BOXES = "cad120/segments_with_2d_boxes.json.gz"


def default_data_dir() -> Path:
    """Return the shared data folder.

    ``$SHARED_DATA_DIR`` if set, else ``<repo root>/../shared/data``, where the repository root
    is found as the first ancestor of this file holding both ``src`` and ``README.md`` or
    ``ros2_ws`` (an installed copy falls back to ``/work/shared/data``'s usual place relative
    to the current working directory).
    """
    env = os.environ.get("SHARED_DATA_DIR")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "src").is_dir() and (parent / "ros2_ws").is_dir():
            return parent.parent / "shared" / "data"
    return Path.cwd().parent / "shared" / "data"
