"""One validation layer: an option value out of its range is refused by the library, so the CLI
and Python refuse the same value with the same one-line message (the library's, naming the
option struct's field), before any work and without writing anything."""
import numpy as np
import pytest

import baresa
from conftest import cli_error_message, run_cli, sphere


def small_model(tmp_path):
    V, F = sphere(6, 10, 0.3)
    x, y, z = V.T
    pose = np.stack([np.stack([0 * x, 0.1 * z * x, 0 * x], 1), np.stack([0.1 * y * z, 0 * y, 0 * y], 1)])
    shape = np.stack([np.stack([0.3 * x, 0 * y, 0 * z], 1), np.stack([0 * x, 0 * y, 0.3 * z], 1)])
    model = baresa.LatentModel(V, F, pose, shape, params=(1, 10, 10, 1, 1, 0.01))
    folder = str(tmp_path / "model")
    model.save(folder)
    return model, folder


def same_refusal(cli, cli_args, python_call, expected):
    """The CLI exits 2 with `expected` as its message, and the Python call raises ValueError
    (baresa.InputError) with the same text."""
    _, err = run_cli(cli, *cli_args, expect=2)
    assert cli_error_message(err) == expected
    with pytest.raises(ValueError) as e:
        python_call()
    assert isinstance(e.value, baresa.InputError)
    assert str(e.value) == expected


def test_out_of_range_options_are_refused_alike_by_the_cli_and_python(cli, tmp_path):
    model, folder = small_model(tmp_path)
    V, F = model.template
    (tmp_path / "seq").mkdir()
    out = tmp_path / "out"
    code = np.zeros(model.code_size)
    same_refusal(cli, ["register-sequence", folder, tmp_path / "seq", "--window", 100, "--out", out, "-q"],
                 lambda: model.register_sequence_folder(str(tmp_path / "seq"), str(out), window=100, quiet=True),
                 "sequence: window must be between 1 and 64, got 100")
    same_refusal(cli, ["register-sequence", folder, tmp_path / "seq", "--fps", 0, "--out", out, "-q"],
                 lambda: model.register_sequence([None], fps=0, quiet=True),
                 "sequence: fps must be above 0 and at most 1000, got 0")
    scan = tmp_path / "scan.obj"
    baresa.save_mesh(str(scan), V, F)
    same_refusal(cli, ["register", folder, scan, "--points", 101, "--out", out, "-q"],
                 lambda: model.register(V, F, points=101, quiet=True),
                 "registration: points must be between 2 and 100, got 101")
    same_refusal(cli, ["register", folder, scan, "--view", "half", "--out", out, "-q"],
                 lambda: model.register(V, F, view="half", quiet=True),
                 "view: expected auto, whole or single, got 'half'")
    same_refusal(cli, ["interpolate", folder, scan, scan, "--points", 1001, "--out", out, "-q"],
                 lambda: model.interpolate(code, code, points=1001, quiet=True),
                 "interpolation: points must be between 2 and 1000, got 1001")
    same_refusal(cli, ["interpolate", folder, scan, scan, "--lambda", -1, "--out", out, "-q"],
                 lambda: model.interpolate(code, code, lambda_=-1, quiet=True),
                 "interpolation: lambda must be a number >= 0, got -1")
    same_refusal(cli, ["extrapolate", folder, scan, scan, "--steps", 10001, "--out", out, "-q"],
                 lambda: model.extrapolate(code, code, 10001, quiet=True),
                 "shoot: K must be between 1 and 10000, got 10001")
    same_refusal(cli, ["extrapolate", folder, scan, scan, "--max-iterations", 0, "--out", out, "-q"],
                 lambda: model.extrapolate(code, code, 4, max_iterations=0, quiet=True),
                 "shoot: max_iterations must be between 1 and 100000, got 0")
    same_refusal(cli, ["generate", folder, "--fit", tmp_path / "fit", "--count", 0, "--out", out, "-q"],
                 lambda: model.generate(np.zeros((1, model.code_size)), count=0, quiet=True),
                 "generate: count must be between 1 and 100000, got 0")
    same_refusal(cli, ["match", scan, scan, "--points", 1, "--out", out, "-q"],
                 lambda: baresa.match(V, F, V, F, points=1, quiet=True),
                 "match: points must be between 2 and 1000, got 1")
    assert not out.exists()  # refused before anything was written
    # A value the CLI cannot parse is the CLI's own message, naming its option.
    _, err = run_cli(cli, "register-sequence", folder, tmp_path / "seq", "--window", "x", "--out", out, expect=2)
    assert cli_error_message(err) == "--window: expected an integer, got 'x'"


def test_values_at_the_bounds_pass_the_checks(tmp_path):
    model, _ = small_model(tmp_path)
    a = np.zeros(model.code_size)
    b = a.copy()
    b[0] = 0.1
    # K = 1 is x_0, x_1 itself; 2 points of the linear model are the two ends.
    frames, _ = model.extrapolate(a, b, 1, backend="reference", quiet=True)
    assert frames.shape[0] == 2
    frames, info = model.interpolate(a, b, points=2, linear=True, backend="reference", quiet=True)
    assert frames.shape[0] == 2
