"""The latent problems of baresa.LatentModel: register and interpolate equal `baresa register`
and `baresa interpolate` (the C++ library), transfer adds the motion's code displacements to
the target's code, train_model recovers the span of the training motions."""
import json

import numpy as np
import pytest

import baresa
from conftest import run_cli, sphere

LATENT_TINY = {"name": "tiny-latent", "stages": [
    {"sigma": 0.15, "lambda": 1e3, "kernel": "varifold", "iterations": 6, "points": 3}]}


TIMINGS = {"seconds", "interpolation_seconds", "seconds_per_step", "retrieval_seconds"}
ARRAYS = {"codes", "vertices", "registered", "refined", "model_frames"}


def without_timings(value):
    """The value with every timing key removed (at any depth): what two runs share."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def assert_same_report(info, ref, cli_only):
    """Python's info dict and the CLI's JSON: the same keys (the CLI adds only `cli_only`, its
    paths and files; Python adds only arrays) and the same values (timings aside)."""
    py_keys = set(info) - ARRAYS
    assert py_keys <= set(ref), sorted(py_keys - set(ref))
    assert set(ref) - py_keys <= set(cli_only), sorted(set(ref) - py_keys - set(cli_only))
    for key in py_keys - TIMINGS:
        assert without_timings(info[key]) == without_timings(ref[key]), key


def smooth_model():
    """A sphere with smooth pose (bends) and shape (scalings) directions."""
    V, F = sphere(8, 14, 0.3)
    x, y, z = V.T
    pose = np.stack([np.stack([0 * x, 0.1 * z * x, 0 * x], 1), np.stack([0.1 * y * z, 0 * y, 0 * y], 1)])
    shape = np.stack([np.stack([0.3 * x, 0 * y, 0 * z], 1), np.stack([0 * x, 0 * y, 0.3 * z], 1)])
    return baresa.LatentModel(V, F, pose, shape, params=(1, 10, 10, 1, 1, 0.01))


def saved_model(tmp_path):
    """smooth_model() and the folder it is saved in (tmp_path/model), for the CLI's side."""
    model = smooth_model()
    folder = str(tmp_path / "model")
    model.save(folder)
    return model, folder


def tiny_schedule_file(tmp_path):
    """LATENT_TINY written to tmp_path/tiny.json, for the CLI's --schedule."""
    sched = tmp_path / "tiny.json"
    sched.write_text(json.dumps(LATENT_TINY))
    return sched


def test_register_equals_the_cli(cli, tmp_path):
    model, folder = saved_model(tmp_path)
    truth = np.array([0.0, 0.0, 0.2, 0.1])  # a scan stretched along x and z
    VT, FT = sphere(11, 17, 0.3)  # another connectivity
    VT = VT * (1 + 0.3 * np.array([truth[2], 0, truth[3]]))
    scan = str(tmp_path / "scan.obj")
    baresa.save_mesh(scan, VT, FT)
    sched = tiny_schedule_file(tmp_path)
    out, _ = run_cli(cli, "register", folder, scan, "--out", tmp_path / "reg", "--schedule", sched,
                     "--points", 3, "--align", "none", "--no-png", "--json", "--quiet")
    ref = json.loads(out)
    code, info = model.register(VT, FT, schedule=LATENT_TINY, points=3, align="none", quiet=True)
    assert np.array_equal(code, np.array(ref["code"]))
    assert_same_report(info, ref, {"scan", "model", "files"})
    for key in ["backend", "precision", "device", "model_fingerprint", "units", "chamfer", "stages"]:
        assert key in info, key
    assert info["codes"].shape == (3, 4) and np.array_equal(info["codes"][-1], code)
    assert np.allclose(info["vertices"][-1], model.decode(code), rtol=0, atol=1e-15)
    # The scan was stretched along x and z: the shape code moves that way.
    assert code[2] > 0.01 and code[3] > 0.01
    # The refinement (on by default, as in the CLI): the same body as refined.obj.
    assert info["refined"].shape == info["registered"].shape and info["refinement"] is not None
    VR, _ = baresa.load_mesh(str(tmp_path / "reg" / "refined.obj"))
    assert np.allclose(VR, info["refined"], rtol=0, atol=1e-5)
    _, plain = model.register(VT, FT, schedule=LATENT_TINY, points=3, align="none", refine=False, quiet=True)
    assert "refined" not in plain and plain["refinement"] is None


def test_interpolate_equals_the_cli_and_linear_is_the_straight_line(cli, tmp_path):
    model, folder = saved_model(tmp_path)
    a, b = np.array([0.0, 0.0, 0.0, 0.0]), np.array([1.0, -1.0, 0.5, 0.2])
    np.save(tmp_path / "a.npy", a)
    np.save(tmp_path / "b.npy", b)
    out, _ = run_cli(cli, "interpolate", folder, tmp_path / "a.npy", tmp_path / "b.npy", "--out", tmp_path / "i",
                     "--points", 4, "--max-iterations", 10, "--no-png", "--json", "--quiet")
    ref = json.loads(out)
    frames, info = model.interpolate(a, b, points=4, max_iterations=10, quiet=True)
    assert frames.shape == (4,) + model.template[0].shape
    # model and ends hold the CLI's paths; Python's say None and "a", "b"
    assert_same_report({k: v for k, v in info.items() if k not in ("model", "ends")}, ref,
                       {"model", "ends", "files", "seconds"})  # seconds: the whole command
    assert info["model"] is None  # a model in memory: no path
    assert [e["kind"] for e in info["ends"]] == [e["kind"] for e in ref["ends"]] == ["code (fixed)"] * 2
    assert info["lambda"] is None and "data_start" in info and "backend" in info  # no scan end
    assert np.array_equal(info["codes"][0], a) and np.array_equal(info["codes"][-1], b)  # fixed ends
    assert info["energy"] <= info["straight_energy"] * (1 + 1e-12)
    lin, li = model.interpolate(a, b, points=4, linear=True, quiet=True)
    assert np.allclose(li["codes"], np.linspace(a, b, 4), atol=1e-15)
    assert np.allclose(lin, model.decode(li["codes"]), atol=1e-15)


def turned(V, degrees, shift):
    """V turned about the vertical (y) by `degrees`, then moved by `shift` (metres)."""
    t = np.radians(degrees)
    R = np.array([[np.cos(t), 0, np.sin(t)], [0, 1, 0], [-np.sin(t), 0, np.cos(t)]])
    return V @ R.T + np.asarray(shift)


def test_interpolate_takes_raw_scans_in_the_frame_the_cli_takes_them(cli, tmp_path):
    model, folder = saved_model(tmp_path)
    sched = tiny_schedule_file(tmp_path)
    # Two scans of another connectivity, in their own frame: the second body stretched, turned
    # by 30 degrees and moved 0.6 m away from the first.
    VS, FS = sphere(11, 17, 0.3)
    files = []
    for name, stretch, deg, shift in [("a", 0.0, 0.0, (0.2, 0.0, 0.1)), ("b", 0.3, 30.0, (0.8, 0.05, 0.1))]:
        V = turned(VS * (1 + np.array([stretch, 0, 0.5 * stretch])), deg, shift)
        baresa.save_mesh(str(tmp_path / f"scan_{name}.ply"), V, FS)
        files.append(tmp_path / f"scan_{name}.ply")
    scans = [baresa.load_mesh(str(f)) for f in files]  # exactly what the CLI reads
    out, _ = run_cli(cli, "interpolate", folder, files[0], files[1], "--out", tmp_path / "i", "--points", 4,
                     "--max-iterations", 10, "--schedule", sched, "--retrieval-points", 3, "--no-png", "--json",
                     "--quiet")
    ref = json.loads(out)
    frames, info = model.interpolate(scan_a=scans[0], scan_b=scans[1], points=4, max_iterations=10,
                                     schedule=LATENT_TINY, retrieval_points=3, quiet=True)
    assert [e["input"] for e in info["ends"]] == ["scan_a", "scan_b"]
    assert [e["kind"] for e in info["ends"]] == [e["kind"] for e in ref["ends"]] == ["scan (registered)"] * 2
    assert info["frame"] == ref["frame"] == "inputs"
    for key in ("data_start", "data_end", "energy"):
        assert info[key] == pytest.approx(ref[key], rel=1e-9), key
    assert np.allclose(info["placements"][0]["translation"], ref["placements"][0]["translation"], atol=1e-12)
    for k in range(4):
        VF, _ = baresa.load_mesh(str(tmp_path / "i" / f"frame_{k:03d}.obj"))
        assert np.allclose(frames[k], VF, rtol=0, atol=1e-5), k
    # The frames lie where the scans are: frame 0 on scan a, frame 3 on scan b (0.6 m away).
    for k, (V, _) in [(0, scans[0]), (3, scans[1])]:
        assert np.linalg.norm(frames[k].mean(0) - V.mean(0)) < 0.05, k
    assert np.linalg.norm(info["model_frames"][0].mean(0) - scans[0][0].mean(0)) > 0.1  # not the model's frame
    with pytest.raises(ValueError, match="give one"):
        model.interpolate(np.zeros(4), None, scan_a=scans[0], scan_b=scans[1], quiet=True)


def test_transfer_moves_the_target_by_the_motion_displacements():
    model = smooth_model()
    motion = np.array([[0.1, 0.2, 0.5, 0.5], [0.3, -0.2, 0.5, 0.5], [0.0, 0.4, 0.5, 0.5]])
    target = np.array([9.0, 9.0, -0.25, 0.75])
    out = model.transfer(motion, target)
    # beta + (alpha_t - alpha_0), the library's rule (model/transfer.hpp)
    assert np.allclose(out, target + (motion - motion[0]), rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="target"):
        model.transfer(motion, target[:3])


def test_train_model_spans_the_training_motions():
    model = smooth_model()
    rng = np.random.default_rng(2)
    sequences = [model.decode(np.c_[np.cumsum(0.1 * rng.standard_normal((6, 2)), 0), np.zeros((6, 2))])
                 for _ in range(3)]
    V, F = model.template
    trained, report = baresa.train_model(V, F, sequences, None, pose_dims=5, shape_dims=0, quiet=True)
    assert report["pose_pairs_available"] == 15 and report["pose_rank"] == 2  # the motions span 2 directions
    assert trained.pose_dims == 2 and trained.shape_dims == 0
    # Every training frame difference lies in the span of the trained pose basis.
    B = trained.pose_basis.reshape(2, -1).T
    d = (sequences[0][1] - sequences[0][0]).ravel()
    residual = d - B @ np.linalg.lstsq(B, d, rcond=None)[0]
    assert np.linalg.norm(residual) <= 1e-8 * np.linalg.norm(d)


def test_extrapolate_is_a_critical_point_of_the_path_energy():
    # A shot path solves the discrete geodesic equation: the path energy's gradient pulled back
    # to the codes (B^T dE/dq) vanishes at every interior point (checked with H2Metric).
    model = smooth_model()
    a0, a1 = np.zeros(4), np.array([0.05, -0.04, 0.03, 0.02])
    frames, info = model.extrapolate(a0, a1, 4, quiet=True)
    assert frames.shape == (5,) + model.template[0].shape and info["codes"].shape == (5, 4)
    assert np.array_equal(info["codes"][1], a1) and len(info["shooting"]) == 3 and info["steps"] == 4
    G = baresa.H2Metric(tuple(model.metric[k] for k in ["a0", "a1", "b1", "c1", "d1", "a2"]), backend="reference")
    E, g = G.path_energy(frames, model.faces, gradient=True)
    B = np.concatenate([model.pose_basis, model.shape_basis]).reshape(4, -1)
    momentum = np.abs(B @ g[1].ravel()).max() + np.abs(B @ g[0].ravel()).max()
    for k in (1, 2, 3):
        assert np.abs(B @ g[k].ravel()).max() <= 1e-6 * momentum
    # From the initial velocity v = K (alpha1 - alpha0) (the library's velocity start solves
    # for alpha_1, so it lands near, not exactly on, alpha0 + v / K).
    f2, i2 = model.extrapolate(a0, 4 * (a1 - a0), 4, velocity=True, quiet=True)
    assert np.array_equal(i2["codes"][0], a0) and len(i2["shooting"]) == 4
    assert np.allclose(i2["codes"][1], a1, rtol=0, atol=0.02 * np.abs(a1).max())
    with pytest.raises(ValueError, match="alpha1"):
        model.extrapolate(a0, a1[:2], 3)


def test_extrapolate_equals_the_cli(cli, tmp_path):
    model, folder = saved_model(tmp_path)
    a0, a1 = np.zeros(4), np.array([0.05, -0.04, 0.03, 0.02])
    np.save(tmp_path / "a.npy", a0)
    np.save(tmp_path / "b.npy", a1)
    out, _ = run_cli(cli, "extrapolate", folder, tmp_path / "a.npy", tmp_path / "b.npy", "--steps", 3,
                     "--out", tmp_path / "x", "--no-png", "--json", "--quiet")
    ref = json.loads(out)
    _, info = model.extrapolate(a0, a1, 3, quiet=True)
    assert_same_report(info, ref, {"model", "inputs", "files"})
    assert np.array_equal(info["codes"], np.load(tmp_path / "x" / "codes.npy"))


def test_library_checks_reach_python(tmp_path):
    model = smooth_model()
    V, F = model.template
    # A scan in millimetres against a model in metres (defect: nonsense with exit 0).
    with pytest.raises(ValueError, match="millimetres"):
        model.register(V * 1000, F, schedule=LATENT_TINY, points=3, align="none", quiet=True)
    # Non-finite codes are refused by decode, encode and transfer alike.
    bad = np.array([0.0, np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="non-finite"):
        model.decode(bad)
    with pytest.raises(ValueError, match="non-finite"):
        model.encode(np.where(np.arange(V.size).reshape(V.shape) == 4, np.nan, V))
    with pytest.raises(ValueError, match="non-finite"):
        model.transfer(np.zeros((2, 4)), bad)
    # A rank-deficient basis is refused when the model is made (not at the first solve).
    pose = np.stack([model.pose_basis[0], 2 * model.pose_basis[0]])
    with pytest.raises(ValueError, match="linearly dependent"):
        baresa.LatentModel(V, F, pose, model.shape_basis)
    with pytest.raises(ValueError, match="zero"):
        baresa.LatentModel(V, F, np.zeros_like(model.pose_basis), model.shape_basis)


def test_register_sequence_equals_the_cli_and_bridges_a_missing_frame(cli, tmp_path):
    model, folder = saved_model(tmp_path)
    sched = tiny_schedule_file(tmp_path)
    seq = tmp_path / "seq"
    seq.mkdir()
    scans = []
    for k in range(4):  # a sphere bending along its first pose direction; frame 2 is missing
        VT, FT = sphere(11, 17, 0.3)
        VT = VT * (1 + 0.3 * np.array([0.1, 0, 0.1]))
        VT[:, 1] += 0.1 * VT[:, 2] * VT[:, 0] * (0.5 * k)
        scans.append(None if k == 2 else (VT, FT))
        if k != 2:
            baresa.save_mesh(str(seq / f"f{k}.obj"), VT, FT)
    listing = tmp_path / "frames.txt"
    listing.write_text("".join(f"seq/f{k}.obj\n" for k in range(4)))
    out, _ = run_cli(cli, "register-sequence", folder, listing, "--out", tmp_path / "reg", "--schedule", sched,
                     "--align", "none", "--no-png", "--json", "--quiet")
    assert json.loads(out)["sequences"][0]["bridged"] == 1
    ref = np.load(str(tmp_path / "reg" / "codes.npy"))
    codes, infos = model.register_sequence(scans, schedule=LATENT_TINY, align="none", quiet=True)
    assert codes.shape == (4, 4)
    assert np.array_equal(codes, ref)
    assert [i["sequence"]["status"] for i in infos] == ["registered", "registered", "bridged", "registered"]
    assert infos[2]["status"] == "bridged" and "missing" in infos[2]["reason"]
    # One shape for the whole sequence; the bend grows with the frames.
    assert np.array_equal(codes[:, 2:], np.repeat(codes[:1, 2:], 4, axis=0))
    assert codes[3, 0] > codes[0, 0]
    summary = json.loads((tmp_path / "reg" / "summary.json").read_text())
    assert [f["status"] for f in summary["frames"]] == ["registered", "registered", "bridged", "registered"]
    assert (tmp_path / "reg" / "frame_0003" / "result.json").exists()
    # Every registered frame as register writes one scan, refined.obj included; a bridged one without.
    assert (tmp_path / "reg" / "frame_0000" / "refined.obj").exists()
    assert not (tmp_path / "reg" / "frame_0002" / "refined.obj").exists()
    # Python writes the same folder.
    outcome = model.register_sequence_folder(str(listing), str(tmp_path / "reg_py"), schedule=LATENT_TINY,
                                             align="none", png=False, quiet=True)
    assert outcome["frames"] == 4 and outcome["bridged"] == 1 and outcome["resumed"] == 0
    assert np.array_equal(np.load(str(tmp_path / "reg_py" / "codes.npy")), ref)
    assert sorted(p.name for p in (tmp_path / "reg_py" / "frame_0001").iterdir()) == \
        sorted(p.name for p in (tmp_path / "reg" / "frame_0001").iterdir())
    # Resumed after a kill: the final frames are kept, the rest solved again.
    (tmp_path / "reg" / "frame_0003" / "result.json").unlink()
    before = (tmp_path / "reg" / "frame_0001" / "result.json").read_text()
    out, _ = run_cli(cli, "register-sequence", folder, listing, "--out", tmp_path / "reg", "--schedule", sched,
                     "--align", "none", "--no-png", "--json", "--quiet")
    assert json.loads(out)["sequences"][0]["resumed"] == 3
    assert (tmp_path / "reg" / "frame_0001" / "result.json").read_text() == before
    assert (tmp_path / "reg" / "frame_0003" / "result.json").exists()
    assert np.load(str(tmp_path / "reg" / "codes.npy")).shape == (4, 4)
