"""Meshes as (V, F) NumPy pairs, and how errors map: InputError -> ValueError with the CLI's
message, DeviceError -> RuntimeError with the OpenCL error name, never a crash."""
import os

import numpy as np
import pytest

import baresa
from conftest import cli_error_message, run_cli, sphere


def test_load_mesh_gives_float64_vertices_and_int_faces(assets):
    V, F = baresa.load_mesh(os.path.join(assets, "cube_quads.obj"))
    assert V.dtype == np.float64 and V.shape == (8, 3)
    assert F.dtype.kind == "i" and F.shape == (12, 3)
    assert V.flags["C_CONTIGUOUS"] and F.min() == 0 and F.max() == 7


@pytest.mark.parametrize("ext", ["obj", "ply"])
def test_save_and_load_round_trip_exactly(tmp_path, ext):
    V, F = sphere(7, 11, 0.37)
    V = V + 1e-9 * np.arange(V.size).reshape(V.shape)  # digits beyond float32
    path = str(tmp_path / f"s.{ext}")
    baresa.save_mesh(path, V, F)
    V2, F2 = baresa.load_mesh(path)
    assert np.array_equal(V2, V)
    assert np.array_equal(F2, F)


def test_input_errors_are_value_errors_with_the_cli_message(cli, assets, tmp_path):
    for name in ["bad_index.obj", "bad_nan.ply", "does_not_exist.obj"]:
        path = os.path.join(assets, name)
        _, err = run_cli(cli, "info", path, expect=2)
        with pytest.raises(ValueError) as e:
            baresa.load_mesh(path)
        assert isinstance(e.value, baresa.InputError)
        assert str(e.value) == cli_error_message(err)


def test_device_errors_are_runtime_errors_with_the_opencl_name(cli, tmp_path):
    with pytest.raises(RuntimeError) as e:
        baresa._raise_device_error(-52)
    assert isinstance(e.value, baresa.DeviceError)
    assert "CL_INVALID_KERNEL_ARGS" in str(e.value)
    # An unknown device spec is a usage error (CLI exit 2): ValueError with the CLI's message.
    V, F = sphere(4, 6)
    a = str(tmp_path / "a.obj")
    baresa.save_mesh(a, V, F)
    _, err = run_cli(cli, "distance", a, a, "--sigma", "0.1", "--device", "no-such-device", expect=2)
    with pytest.raises(ValueError) as e:
        baresa.VarifoldKernel(0.1, device="no-such-device")
    assert str(e.value) == cli_error_message(err)


def test_bad_arrays_raise_value_errors_naming_the_argument():
    V, F = sphere(4, 6)
    k = baresa.VarifoldKernel(0.5, backend="reference")
    bad = [
        ((V[:, :2], F, V, F), "source V"),                       # (n, 2)
        ((V, F.astype(np.float64), V, F), "source F"),           # float faces
        ((V, F, V, F + 1000), "target"),                         # out-of-range index
        ((V, -F, V, F), "source F"),                             # negative index
        ((np.full_like(V, np.nan), F, V, F), "source"),          # non-finite
        ((V, F[:0], V, F), "source"),                            # no faces
        (("not an array", F, V, F), "source V"),
    ]
    for args, name in bad:
        with pytest.raises(ValueError, match=name):
            k.distance(*args)
    with pytest.raises(ValueError, match="sum method"):
        baresa.VarifoldKernel(0.1, sum_method="fast")
    with pytest.raises(ValueError, match="backend"):
        baresa.VarifoldKernel(0.1, backend="fast")
    with pytest.raises(TypeError):  # the sum method and the backend have their own names
        baresa.VarifoldKernel(0.1, method="dense")
    with pytest.raises(TypeError):
        baresa.H2Metric(method="reference")
    with pytest.raises(ValueError, match="sigma"):
        baresa.VarifoldKernel(-1.0)
    with pytest.raises(ValueError, match="kernel"):
        baresa.VarifoldKernel(0.1, kernel="gauss")


def test_any_float_and_integer_layout_is_accepted():
    V, F = sphere(5, 9)
    k = baresa.VarifoldKernel(0.4, backend="reference")
    d = k.distance(V, F, 1.1 * V, F)
    same = [
        (V.astype(np.float32).astype(np.float64), F.astype(np.int32)),
        (np.asfortranarray(V), F.astype(np.uint32)),
        (V.tolist(), F.tolist()),
    ]
    assert k.distance(*same[0], 1.1 * V, F) == pytest.approx(d, rel=1e-6)
    for Vx, Fx in same[1:]:
        assert k.distance(Vx, Fx, 1.1 * V, F) == d
    strided = np.zeros((V.shape[0], 6))
    strided[:, ::2] = V
    assert k.distance(strided[:, ::2], F, 1.1 * V, F) == d
