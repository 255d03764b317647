"""baresa.VarifoldKernel: values equal `baresa distance --json` (the C++ library), gradients
agree with central finite differences taken from Python, long calls release the GIL."""
import json
import threading
import time

import numpy as np
import pytest

import baresa
from conftest import run_cli, sphere


@pytest.mark.parametrize("kernel", ["varifold", "current"])
@pytest.mark.parametrize(
    "options,flags",
    [
        ({}, []),
        ({"sum_method": "dense"}, ["--sum-method", "dense"]),
        ({"sum_method": "truncated"}, ["--truncate"]),
        ({"backend": "reference"}, ["--backend", "reference"]),
    ],
)
def test_distance_equals_the_cli(cli, tmp_path, pair, kernel, options, flags):
    V, F, VT, FT = pair
    a, b = str(tmp_path / "a.obj"), str(tmp_path / "b.ply")
    baresa.save_mesh(a, V, F)
    baresa.save_mesh(b, VT, FT)
    out, _ = run_cli(cli, "distance", a, b, "--sigma", "0.1", "--kernel", kernel, "--json", "--quiet", *flags)
    ref = json.loads(out)
    k = baresa.VarifoldKernel(0.1, kernel=kernel, **options)
    got = k.breakdown(V, F, VT, FT)
    for key in ["aa", "ab", "bb", "distance", "sqrt_distance"]:
        assert got[key] == ref[key], key  # the same library, the same order of sums
    assert k.distance(V, F, VT, FT) == ref["distance"]
    assert k.inner(V, F, VT, FT) == ref["ab"]
    target = k.prepare(VT, FT)
    assert target.self_inner == ref["bb"]
    assert k.distance(V, F, target) == ref["distance"]
    assert k.device == ref["device"]


def test_gradient_matches_central_differences():
    V, F = sphere(6, 10, 0.3)
    VT, FT = sphere(7, 13, 0.3, wobble=0.1)
    rng = np.random.default_rng(7)
    for kernel in ["varifold", "current"]:
        k = baresa.VarifoldKernel(0.12, kernel=kernel, backend="reference")
        D, G = k.distance(V, F, VT, FT, gradient=True)
        assert G.shape == V.shape and G.dtype == np.float64
        target = k.prepare(VT, FT)
        D2, G2 = k.distance(V, F, target, gradient=True)
        assert D2 == D and np.array_equal(G2, G)
        for _ in range(4):
            H = rng.standard_normal(V.shape)
            h = 1e-5
            fd = (k.distance(V + h * H, F, target) - k.distance(V - h * H, F, target)) / (2 * h)
            assert np.sum(G * H) == pytest.approx(fd, rel=1e-6, abs=1e-12 * abs(D))


def test_opencl_fp64_gradient_agrees_with_the_reference():
    V, F = sphere(8, 14, 0.3)
    VT, FT = sphere(9, 17, 0.3, wobble=0.1)
    Dr, Gr = baresa.VarifoldKernel(0.1, backend="reference").distance(V, F, VT, FT, gradient=True)
    Do, Go = baresa.VarifoldKernel(0.1, sum_method="dense", precision="fp64").distance(V, F, VT, FT, gradient=True)
    assert Do == pytest.approx(Dr, rel=1e-9)
    assert np.abs(Go - Gr).max() <= 1e-8 * np.abs(Gr).max()


def test_a_long_call_releases_the_gil():
    # While a worker thread sits in a long C++ call, the main thread keeps running Python:
    # the longest pause between two of its loop iterations stays far below the call's length
    # (a call that kept the GIL would pause it for the whole call).
    V, F = sphere(60, 120, 0.3)  # 14k faces: the double-precision reference takes seconds
    W = 1.01 * V
    k = baresa.VarifoldKernel(0.05, backend="reference")
    done = threading.Event()
    seconds = []

    def work():
        t0 = time.perf_counter()
        k.distance(V, F, W, F)
        seconds.append(time.perf_counter() - t0)
        done.set()

    t = threading.Thread(target=work)
    longest, last = 0.0, time.perf_counter()  # before start(): a held GIL may block start() itself
    t.start()
    while not done.is_set():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    t.join()
    assert seconds[0] > 0.2, "the call is too short to tell"
    assert longest < 0.5 * seconds[0], (longest, seconds[0])
