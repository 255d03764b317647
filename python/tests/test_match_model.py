"""baresa.match equals `baresa match --json` (the path and match.json), progress goes to
stderr unless quiet; baresa.LatentModel decodes q̄ + B alpha and round-trips its folder."""
import json
import os

import numpy as np
import pytest

import baresa
from conftest import TINY_SCHEDULE, run_cli, sphere


def test_match_equals_the_cli(cli, tmp_path, tiny_schedule, pair, capfd):
    V, F, VT, FT = pair
    a, b = str(tmp_path / "a.obj"), str(tmp_path / "b.obj")
    baresa.save_mesh(a, V, F)
    baresa.save_mesh(b, VT, FT)
    out_dir = tmp_path / "out"
    out, _ = run_cli(cli, "match", a, b, "--out", out_dir, "--schedule", tiny_schedule, "--no-png", "--json", "--quiet")
    ref = json.loads(out)
    capfd.readouterr()
    path, info = baresa.match(V, F, VT, FT, schedule=TINY_SCHEDULE, quiet=True, source_name=a, target_name=b)
    assert capfd.readouterr().err == ""  # quiet
    assert path.shape == (3,) + V.shape
    for i in range(3):
        Vi, Fi = baresa.load_mesh(str(out_dir / f"path_{i:02d}.obj"))
        assert np.array_equal(path[i], Vi)  # OBJ keeps 17 digits
        assert np.array_equal(Fi, F)
    assert set(info) == (set(ref) - {"files"}) | {"target_vertices"}
    for key in ["source", "target", "schedule", "parameters", "symmetric", "compute", "points", "energy", "terms"]:
        assert info[key] == ref[key], key
    for s, r in zip(info["stages"], ref["stages"]):
        for key in s:
            if key != "seconds":
                assert s[key] == r[key], key
    assert np.array_equal(info["target_vertices"], VT)


def test_match_progress_and_options(pair, capfd):
    V, F, VT, FT = pair
    path, info = baresa.match(V, F, VT, FT, schedule=TINY_SCHEDULE, points=2, align="rigid")
    err = capfd.readouterr().err
    assert "baresa: " in err  # progress on stderr by default
    assert path.shape[0] == 2 and info["points"] == 2
    assert set(info["alignment"]) >= {"rotation", "translation", "scale", "data_before", "data_after"}
    assert info["stages"][0]["data"] < info["alignment"]["data_before"]
    with pytest.raises(ValueError, match="schedule"):
        baresa.match(V, F, VT, FT, schedule="no-such-schedule", quiet=True)
    with pytest.raises(ValueError, match="points"):
        baresa.match(V, F, VT, FT, points=1, quiet=True)
    # One alignment grammar with register: align is none|rigid|similarity, align_scale is gone.
    with pytest.raises(ValueError, match="none, rigid or similarity"):
        baresa.match(V, F, VT, FT, align="sideways", quiet=True)
    with pytest.raises(TypeError):
        baresa.match(V, F, VT, FT, align=True, align_scale=True, quiet=True)
    with pytest.raises(ValueError, match="sum method"):
        baresa.match(V, F, VT, FT, sum_method="fast", quiet=True)


def toy_model():
    V, F = sphere(5, 8, 0.3)
    rng = np.random.default_rng(11)
    pose = 0.01 * rng.standard_normal((3,) + V.shape)
    shape = 0.01 * rng.standard_normal((2,) + V.shape)
    return V, F, pose, shape


def test_latent_model_decodes_encodes_and_round_trips(tmp_path):
    V, F, pose, shape = toy_model()
    model = baresa.LatentModel(V, F, pose, shape, params=(1, 10, 10, 1, 1, 0.1))
    assert (model.pose_dims, model.shape_dims, model.code_size) == (3, 2, 5)
    alpha = np.array([0.5, -1.0, 2.0, 0.25, -0.75])
    expected = V + np.tensordot(alpha[:3], pose, axes=1) + np.tensordot(alpha[3:], shape, axes=1)
    q = model.decode(alpha)
    assert np.allclose(q, expected, rtol=0, atol=1e-15)
    assert np.allclose(model.encode(q), alpha, atol=1e-9)
    batch = model.decode(np.stack([alpha, 2 * alpha]))
    assert batch.shape == (2,) + V.shape and np.array_equal(batch[0], q)
    assert np.array_equal(model.shape_part(alpha), alpha[3:])
    assert np.array_equal(model.with_shape(alpha, [1.0, 2.0])[3:], [1.0, 2.0])
    folder = str(tmp_path / "model")
    model.save(folder)
    loaded = baresa.LatentModel.load(folder)
    assert np.array_equal(loaded.pose_basis, pose) and np.array_equal(loaded.shape_basis, shape)
    assert np.array_equal(loaded.template[0], V) and np.array_equal(loaded.faces, F)
    assert loaded.metric == {"a0": 1, "a1": 10, "b1": 10, "c1": 1, "d1": 1, "a2": 0.1}
    assert np.array_equal(loaded.decode(alpha), q)


def test_latent_model_errors(tmp_path):
    V, F, pose, shape = toy_model()
    with pytest.raises(ValueError, match="does_not_exist"):
        baresa.LatentModel.load(str(tmp_path / "does_not_exist"))
    with pytest.raises(ValueError, match="pose_basis"):
        baresa.LatentModel(V, F, pose[:, :-1], shape)
    model = baresa.LatentModel(V, F, pose, None)
    assert model.shape_dims == 0
    with pytest.raises(ValueError):
        model.decode(np.zeros(5))
    with pytest.raises(ValueError, match="q"):
        model.encode(V[:-1])


def test_latent_model_metadata_lists():
    V, F, pose, shape = toy_model()
    model = baresa.LatentModel(V, F, pose, shape)
    model.pose_explained_variance = [0.5, 0.3, 0.2]
    model.notes = ["made in a test"]
    assert model.pose_explained_variance == [0.5, 0.3, 0.2] and model.notes == ["made in a test"]
    assert isinstance(model.provenance, dict)
