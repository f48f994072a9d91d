"""The GP-LCRF hand model shipped with the package (``anticipation_node/data/default_model.npz``).

``anticipation_node`` loads it when ``model_path`` is ``'default'`` (the default; an empty
``model_path`` learns a model at start-up instead, with ``learn_default_model``), so that it
answers as soon as it is up (the file loads in under 0.1 s, ``python -m
anticipation_node.evaluation.benchmark --model-load 20``) instead of learning for about half a
minute first. It is the 2-D GP-LCRF of the
UTKinect evaluation (``evaluation/utkinect_trajectories.py``: the same hyperparameters
``EVALUATED``, the human-term weight chosen on the training sequences), learned on *all* ten
UTKinect subjects and able to anticipate up to 10 s ahead. The motion library is stored as its
training sequences to 0.1 mm (``MotionLibrary.to_npz_dict``; 3.3 MB instead of the 120 MB of
its 15,251 windows of 10 s). Rebuild it (well under a minute on 2 cores) with::

    OPENBLAS_NUM_THREADS=1 PYTHONPATH=src/anticipation_node python -m anticipation_node.default_model --seed 0

The file holds arrays only (``HandTrajectoryAnticipator.save``; read with ``allow_pickle=False``).
"""
from __future__ import annotations

import argparse
from importlib import resources
from pathlib import Path

from perception_node.evaluation.cli import prepare_output, require_shared_data

from .data_paths import UTKINECT_LABELS, default_data_dir

__all__ = ["default_model_path", "learn_default_model", "main"]

#: Longest horizon of the shipped model, seconds (the node's ``horizon_s`` range).
HORIZON_S = 10.0


def default_model_path() -> Path:
    """Path of the model shipped inside the package."""
    return Path(str(resources.files("anticipation_node") / "data" / "default_model.npz"))


def learn_default_model(data_dir, random_state=0):
    """Learn the shipped model's recipe on every UTKinect sequence under ``data_dir``.

    Parameters
    ----------
    data_dir : path
        Shared data folder (holding ``utkinect/``).
    random_state : int
        Seed of the active set, the GPLVM initialisation and the weight calibration.

    Returns
    -------
    HandTrajectoryAnticipator
        Fitted, ``human_model="gplvm"``, 2-D latent space, ``horizon_s = 10``.
    """
    from .evaluation.utkinect_trajectories import EVALUATED, uniform_sequences
    from .hand_anticipation import HandTrajectoryAnticipator
    seqs = [u for u, _ in uniform_sequences(Path(data_dir))]
    if not seqs:
        raise ValueError(f"data_dir: no UTKinect sequences under {data_dir}")
    return HandTrajectoryAnticipator(human_model="gplvm", n_components=2, horizon_s=HORIZON_S,
                                     random_state=random_state, **EVALUATED).fit(seqs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "data"
                    / "default_model.npz")
    args = ap.parse_args(argv)
    require_shared_data(ap, args.data_dir, UTKINECT_LABELS)
    prepare_output(ap, "--out", args.out)
    model = learn_default_model(args.data_dir, random_state=args.seed)
    model.save(args.out)
    print(f"wrote {args.out} ({args.out.stat().st_size / 1e6:.2f} MB): "
          f"{len(model.library_.descriptors_)} motion windows, human-term weight "
          f"{model.model_weight_:g}")


if __name__ == "__main__":
    main()
