"""baresa.H2Metric: path energy and terms equal `baresa energy --json`, the gradient agrees
with central finite differences, and the metric agrees with the energy of a short path."""
import json

import numpy as np
import pytest

import baresa
from conftest import run_cli, sphere

PARAMS = (1.0, 2.0, 3.0, 0.5, 0.7, 0.01)


def bent_path(N=3):
    V, F = sphere(6, 10, 0.3)
    path = np.stack([V * (1 + 0.1 * t) + 0.02 * t * np.sin(5 * V[:, [1, 2, 0]]) for t in np.linspace(0, 1, N)])
    return path, F


@pytest.mark.parametrize("backend,flags", [("opencl", []), ("reference", ["--backend", "reference"])])
def test_path_energy_equals_the_cli(cli, tmp_path, backend, flags):
    path, F = bent_path(3)
    files = []
    for i, q in enumerate(path):
        files.append(str(tmp_path / f"q{i}.obj"))
        baresa.save_mesh(files[-1], q, F)
    out, _ = run_cli(cli, "energy", *files, "--params", ",".join(map(str, PARAMS)), "--json", "--quiet", *flags)
    ref = json.loads(out)
    G = baresa.H2Metric(PARAMS, backend=backend)
    assert G.path_energy(path, F) == ref["energy"]
    assert G.path_terms(path, F) == ref["terms"]
    assert G.params == dict(zip(["a0", "a1", "b1", "c1", "d1", "a2"], PARAMS))


def test_path_energy_gradient_matches_central_differences():
    path, F = bent_path(4)
    G = baresa.H2Metric(PARAMS, backend="reference")
    E, grad = G.path_energy(path, F, gradient=True)
    assert grad.shape == path.shape
    rng = np.random.default_rng(3)
    for _ in range(4):
        H = rng.standard_normal(path.shape)
        h = 1e-6
        fd = (G.path_energy(path + h * H, F) - G.path_energy(path - h * H, F)) / (2 * h)
        assert np.sum(grad * H) == pytest.approx(fd, rel=1e-6)


def test_metric_is_the_energy_of_a_two_point_path_and_flat_is_its_row():
    path, F = bent_path(2)
    q = path[0]
    rng = np.random.default_rng(5)
    h = 0.01 * rng.standard_normal(q.shape)
    k = 0.01 * rng.standard_normal(q.shape)
    G = baresa.H2Metric(PARAMS, backend="reference")
    # E(q - h/2, q + h/2) = G_q(h, h): midpoint q, difference h, N - 1 = 1.
    assert G.path_energy(np.stack([q - h / 2, q + h / 2]), F) == pytest.approx(G.inner(q, F, h, h), rel=1e-12)
    assert np.sum(G.flat(q, F, h) * k) == pytest.approx(G.inner(q, F, h, k), rel=1e-10)
    assert G.inner(q, F, h, k) == pytest.approx(G.inner(q, F, k, h), rel=1e-12)
    assert sum(G.terms(q, F, h, k).values()) == pytest.approx(G.inner(q, F, h, k), rel=1e-12)
    # d/dq G_q(h, h) by central differences.
    d = G.foot_point_gradient(q, F, h)
    H = rng.standard_normal(q.shape)
    e = 1e-6
    fd = (G.inner(q + e * H, F, h, h) - G.inner(q - e * H, F, h, h)) / (2 * e)
    assert np.sum(d * H) == pytest.approx(fd, rel=1e-6)


def test_opencl_agrees_with_the_reference_and_a_new_connectivity_is_picked_up():
    path, F = bent_path(3)
    Gr = baresa.H2Metric(PARAMS, backend="reference")
    Go = baresa.H2Metric(PARAMS, precision="fp64")
    assert Go.compute == "opencl fp64" or Go.compute == "opencl fp32"
    Er, gr = Gr.path_energy(path, F, gradient=True)
    Eo, go = Go.path_energy(path, F, gradient=True)
    tol = 1e-9 if Go.compute.endswith("fp64") else 1e-4
    assert Eo == pytest.approx(Er, rel=tol)
    assert np.abs(go - gr).max() <= tol * np.abs(gr).max()
    V2, F2 = sphere(5, 8, 0.3)
    p2 = np.stack([V2, 1.1 * V2])
    assert Go.path_energy(p2, F2) == pytest.approx(Gr.path_energy(p2, F2), rel=tol)


def test_h2_input_errors():
    path, F = bent_path(3)
    G = baresa.H2Metric(PARAMS, backend="reference")
    with pytest.raises(ValueError, match="at least 2"):
        G.path_energy(path[:1], F)
    with pytest.raises(ValueError, match="path"):
        G.path_energy(path[0], F)
    with pytest.raises(ValueError, match="F"):
        G.path_energy(path, F + path.shape[1])
    with pytest.raises(ValueError, match="params"):
        baresa.H2Metric((1, 2, 3))
    with pytest.raises(ValueError, match="non-negative"):
        baresa.H2Metric("1,1,1,1,1,-1")
