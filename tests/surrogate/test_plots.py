"""Tests of surrogate.plots."""

import numpy as np
import pytest

from surrogate import Kriging, latin_hypercube, plot_loo


@pytest.fixture(scope="module")
def model():
    X = latin_hypercube(15, [[0.0, 1.0], [0.0, 2.0]], seed=1)
    return Kriging().fit(X, np.c_[np.sin(3 * X[:, 0]) + X[:, 1], X[:, 0] * X[:, 1]])


@pytest.mark.parametrize("suffix, magic", [(".png", b"\x89PNG"), (".svg", b"<?xml")])
def test_plot_loo_writes_by_suffix(model, tmp_path, suffix, magic):
    p = tmp_path / f"loo{suffix}"
    fig = plot_loo(model, p, output_names=["CL", "CD"])
    assert p.read_bytes().startswith(magic)
    assert len(fig.axes) == 2 and "CL" in fig.axes[0].get_title()
    assert "RMSE" in fig.axes[1].get_title()


def test_plot_loo_bad_suffix_and_names(model, tmp_path):
    with pytest.raises(ValueError, match="must end in one of"):
        plot_loo(model, tmp_path / "loo.pdf")
    with pytest.raises(ValueError, match="output_names has 1 names for 2 outputs"):
        plot_loo(model, output_names=["CL"])
