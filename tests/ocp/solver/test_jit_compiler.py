"""The JIT object cache's compiler command: one compilation per object, however many
processes ask for it at once, and the cache key of a Function known before compiling."""

from __future__ import annotations

import subprocess
import sys

import casadi as ca
import pytest

from ocp.solver import jit_compiler
from ocp.solver.jit_cache import Compilation, compiler_available, is_cached, jit_cache_dir


def _function() -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("cached_f", [x], [ca.sin(x) * x[0] + ca.exp(x[1])])


@pytest.fixture
def cache(tmp_path, monkeypatch):
    if not compiler_available():
        pytest.skip("no C compiler")
    monkeypatch.setenv("LANDING_OPT_CACHE", str(tmp_path))
    return jit_cache_dir()


def test_processes_asking_together_compile_an_object_once(cache, tmp_path):
    src = tmp_path / "f.c"
    gen = ca.CodeGenerator("f.c", {"prefix": "jit"})
    gen.add(_function())
    src.write_text((tmp_path / gen.generate(str(tmp_path) + "/")).read_text())
    cmd = [sys.executable, jit_compiler.__file__, "--cache", str(cache)]
    procs = [
        subprocess.Popen([*cmd, "-O1", "-fPIC", "-c", str(src), "-o", str(tmp_path / f"o{i}.o")])
        for i in range(3)
    ]
    assert [p.wait() for p in procs] == [0, 0, 0]
    assert len(list(cache.glob("*.o"))) == 1  # one object, shared
    assert not list(cache.glob("*.lock")) and not list(cache.glob("*.tmp"))
    blobs = {(tmp_path / f"o{i}.o").read_bytes() for i in range(3)}
    assert len(blobs) == 1


def test_a_compilation_fills_the_cache_that_the_jit_then_hits(cache):
    f = _function()
    assert not is_cached(f, ["-O1"])
    job = Compilation([(f, ["-O1"])])
    assert job.names == ["cached_f"]
    job.wait()
    assert is_cached(f, ["-O1"]) and not is_cached(f, ["-O2"])
    objects = sorted(cache.glob("*.o"))
    from ocp.solver.jit_cache import jit_options

    x = f.sx_in(0)
    g = ca.Function("cached_f", [x], [ca.sin(x) * x[0] + ca.exp(x[1])], jit_options(["-O1"]))
    assert float(g([0.1, 0.2, 0.3])[0]) == float(f([0.1, 0.2, 0.3])[0])
    assert sorted(cache.glob("*.o")) == objects  # CasADi's JIT found the same object
    assert Compilation([(f, ["-O1"])]).names == []  # nothing left to compile


def test_the_flags_come_from_the_environment_and_keep_the_numbers(cache, monkeypatch, example_dyn):
    """``$LANDING_OPT_JIT_FLAGS`` sets the compiler flags (default ``-O1``), part of the
    cache key; the point model compiled at ``-O0`` and at ``-O1`` gives the same numbers
    bit for bit, values and Jacobian."""
    import numpy as np

    from ocp.solver.jit_cache import DEFAULT_JIT_FLAGS, JIT_FLAGS_ENV, jit_flags, jit_options

    monkeypatch.delenv(JIT_FLAGS_ENV, raising=False)
    assert jit_flags() == DEFAULT_JIT_FLAGS == ("-O1",)
    monkeypatch.setenv(JIT_FLAGS_ENV, "-O0 -fno-math-errno")
    assert jit_flags() == ("-O0", "-fno-math-errno")
    assert jit_options()["jit_options"]["flags"] == ["-O0", "-fno-math-errno"]
    x, u = ca.SX.sym("x", 7), ca.SX.sym("u", 2)
    xdot, _ = example_dyn.fy(x, u, 1.0)
    out = ca.vertcat(xdot, ca.vec(ca.jacobian(xdot, ca.vertcat(x, u))))
    rng = np.random.default_rng(3)
    lo = np.array([0.0, 100.0, 60.0, -5.0, -0.05, -0.02, 0.2])  # x, h, vx, vh, theta, q, power
    hi = np.array([1000.0, 300.0, 80.0, 0.0, 0.1, 0.02, 0.8])
    args = [rng.uniform(lo, hi), [-0.05, 0.5]]
    values = []
    for flags in (["-O0"], ["-O1"]):
        f = ca.Function("flags_f", [x, u], [out], jit_options(flags))
        values.append(np.asarray(f(*args)).ravel())
    assert len(list(cache.glob("*.o"))) == 2  # one object per flag set
    assert np.all(np.isfinite(values[0])) and np.array_equal(values[0], values[1])
