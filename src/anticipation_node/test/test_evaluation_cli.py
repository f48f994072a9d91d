"""The evaluation programs refuse missing inputs at start and keep their results."""
import json
import subprocess
import sys

import pytest


def _run(module, *args, cwd=None):
    return subprocess.run([sys.executable, "-m", module, *map(str, args)], capture_output=True,
                          text=True, timeout=120, cwd=cwd)


@pytest.mark.parametrize("module", ["anticipation_node.evaluation.cad120_labels",
                                    "anticipation_node.evaluation.utkinect_trajectories",
                                    "anticipation_node.evaluation.potential_weights",
                                    "anticipation_node.default_model"])
def test_missing_data_dir_is_refused_in_one_line(module, tmp_path):
    proc = _run(module, "--data-dir", tmp_path / "none", "--out", tmp_path / "new" / "r.json")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]
    assert f"error: --data-dir {tmp_path / 'none'}: no " in last
    assert "shared/data/README.md" in last
    assert not (tmp_path / "new").exists()


def test_missing_sweep_json_is_refused_before_the_latent_figure(tmp_path, data_dir):
    missing = tmp_path / "utk.json"
    proc = _run("anticipation_node.evaluation.figures", "--data-dir", data_dir,
                "--utkinect-json", missing, "--figures-dir", tmp_path / "figs")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].endswith(
        f"--utkinect-json {missing}: no such file or folder (make it with: python -m "
        f"anticipation_node.evaluation.utkinect_trajectories --out {missing})")
    assert not (tmp_path / "figs").exists()


def test_cad120_labels_makes_the_output_folder_and_keeps_its_json(tmp_path, data_dir):
    # the reviewer's run: it printed its tables, then lost them to FileNotFoundError
    out = tmp_path / "not" / "yet" / "cad.json"
    proc = _run("anticipation_node.evaluation.cad120_labels", "--data-dir", data_dir, "--quick",
                "--models", "Chance", "--subjects", "Subject1", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(out.read_text())["folds"] == ["Subject1"]


def test_benchmark_times_loads_of_the_shipped_model_without_data(tmp_path):
    """The load time quoted in anticipation.md had no command; it needs no shared data."""
    proc = _run("anticipation_node.evaluation.benchmark", "--model-load", 2,
                "--data-dir", tmp_path / "none")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("shipped model default_model.npz (3.")
    assert "2 loads: " in proc.stdout and "s median" in proc.stdout


def test_benchmark_refuses_a_negative_count(tmp_path):
    proc = _run("anticipation_node.evaluation.benchmark", "--model-load", -1)
    assert proc.returncode == 2 and "expected a count >= 0" in proc.stderr


def test_model_load_refuses_no_repeats():
    from anticipation_node.evaluation.benchmark import model_load
    with pytest.raises(ValueError, match="repeats: expected >= 1"):
        model_load(0)
