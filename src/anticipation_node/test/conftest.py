import os
import sys
from pathlib import Path

# Small matrices: BLAS threads only fight over the 2 shared cores (measured 50x slower under load).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

# the synthetic-data helpers beside the tests
sys.path.insert(0, str(Path(__file__).resolve().parent))

import pytest  # noqa: E402

from anticipation_node.data_paths import default_data_dir


@pytest.fixture
def data_dir():
    d = default_data_dir()
    if not (d / "cad120").is_dir() or not (d / "utkinect").is_dir():
        pytest.skip(f"shared data not found at {d} (set SHARED_DATA_DIR); real-data test skipped")
    return d
