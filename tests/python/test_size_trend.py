"""dustagg.size_trend: the weighted law q(N) = q_inf + c N^(-1/3) and its propagated error, and the command
on real sweep outputs (two target sizes of one kind, written by the dustagg under test)."""
import math

import numpy as np
import pytest

from dustagg import size_trend
from dustagg.size_trend import fit_size_law


def test_the_law_is_recovered_from_points_on_it():
    sizes = np.array([256.0, 512.0, 1024.0, 4096.0])
    values = 2.5 - 4.0 * sizes ** (-1.0 / 3.0)
    law = fit_size_law(sizes, values, np.full(4, 0.1))
    assert law.q_inf == pytest.approx(2.5, rel=1e-12) and law.c == pytest.approx(-4.0, rel=1e-12)
    # Exact points have chi^2 = 0: the errors are those of the weights alone, never scaled down.
    assert law.at(1e5)[1] > 0.0


def test_two_sizes_give_the_line_through_both_and_its_propagated_error():
    # Two points, q_i +- s: q_inf = (q2 x1 - q1 x2)/(x1 - x2) with x = N^(-1/3), so its error is
    # s sqrt(x1^2 + x2^2)/|x1 - x2|; at N -> infinity the law's error is that of q_inf.
    x1, x2, s = 256 ** (-1 / 3), 512 ** (-1 / 3), 0.2
    law = fit_size_law([256, 512], [1.9, 2.1], [s, s])
    assert law.at(256)[0] == pytest.approx(1.9, abs=1e-12) and law.at(512)[0] == pytest.approx(2.1, abs=1e-12)
    assert law.at(1e30)[1] == pytest.approx(s * math.hypot(x1, x2) / abs(x1 - x2), rel=1e-6)


def test_scatter_beyond_the_errors_widens_them():
    sizes = [256, 512, 1024, 2048]
    scattered = fit_size_law(sizes, [1.0, 3.0, 1.0, 3.0], [0.1] * 4)
    tight = fit_size_law(sizes, [1.0, 3.0, 1.0, 3.0], [10.0] * 4)  # chi^2/dof < 1: not scaled
    assert scattered.at(1e5)[1] > 5 * 0.1 * tight.at(1e5)[1] / 10.0


@pytest.mark.parametrize("sizes, errors, message", [
    ([256, 256], [0.1, 0.1], "two or more distinct sizes"),
    ([256, 512], [0.1, 0.0], "positive, finite error"),
])
def test_a_law_that_cannot_be_fitted_is_refused(sizes, errors, message):
    with pytest.raises(ValueError, match=message):
        fit_size_law(sizes, [1.0, 2.0], errors)


def test_the_command_on_two_sizes_of_one_kind(dustagg_exe, tmp_path, capsys):
    from conftest import DATA, run_dustagg
    out = tmp_path / "sizes"
    run_dustagg(dustagg_exe, "erode", DATA / "sweeps" / "size_trend.toml", "--backend", "kokkos-serial", "--output", out)
    assert size_trend.main([str(out), "--at", "pca=8e4", "--figure", str(tmp_path / "fig")]) == 0
    table = capsys.readouterr().out
    rows = [line for line in table.splitlines() if line.startswith("| pca |")]
    assert len(rows) == 3 and "8e+04" in rows[2], table  # two sizes and the extrapolation
    assert (tmp_path / "fig" / "size_trend.png").stat().st_size > 0
    assert (tmp_path / "fig" / "epsilon_vs_velocity_pca.png").stat().st_size > 0  # the kind's targets together


def test_one_size_of_each_kind_has_no_law(aggregate_sweep, capsys):
    assert size_trend.main([str(aggregate_sweep)]) == 1
    assert "no target kind has fits at two or more sizes" in capsys.readouterr().err
