"""Each figure function on small real sweeps, checked through matplotlib's objects (not pixels): labels,
the number of points and their values (the seed mean, recomputed here from the table), the fitted lines
(from fits.json) and the v_AE marks."""
import numpy as np
import pytest

import dustagg
from dustagg import figures


def artists(figure, gid):
    (axes,) = figure.axes
    return [line for line in axes.get_lines() if line.get_gid() == gid]


def legend_texts(figure):
    return [t.get_text() for t in figure.axes[0].get_legend().get_texts()]


@pytest.fixture(scope="module")
def sweep(aggregate_sweep):
    return dustagg.read_sweep(aggregate_sweep)


def test_epsilon_vs_velocity_points_fits_and_v_AE(sweep):
    fig = figures.epsilon_vs_velocity(sweep)
    (axes,) = fig.axes
    assert "varepsilon" in axes.get_ylabel() and "m s" in axes.get_xlabel()
    (data,) = artists(fig, "data")  # one target, one variant
    rows = sweep.results.select(barrage=1.0, projectile_size=1.0)
    fit = sweep.fits.epsilon_fit("pca", "viscoelastic", 1)
    # The points are the barrages dustagg fitted (the others are drawn hollow).
    if fit.rows_left_out:
        rows = rows.where(~((rows["ended_by"] == "max_duration") & (rows["unresolved_projectile_monomers"] > 0)))
    v = sorted(set(rows["velocity_m_s"]))
    np.testing.assert_array_equal(data.get_xdata(), v)
    np.testing.assert_allclose(data.get_ydata(), [rows.select(velocity_m_s=x)["epsilon"].mean() for x in v])
    (line,) = artists(fig, "fit")
    np.testing.assert_allclose(line.get_ydata(), fit.a_per_m_s * line.get_xdata() + fit.b)
    (mark,) = artists(fig, "v_AE")
    assert mark.get_xdata()[0] == pytest.approx(fit.v_AE_m_s) and mark.get_ydata()[0] == 0.0
    texts = legend_texts(fig)
    assert any(t.startswith(r"$\varepsilon = (") for t in texts)
    assert any("A\\to E" in t and f"{fit.v_AE_m_s:.3g}" in t for t in texts)


def test_barrages_left_out_of_the_fit_are_drawn_hollow(sweep):
    # The sweep's slowest runs end before some projectiles arrive (physics.md §7.5: not bounced, unresolved).
    sizes = [f.projectile_size for f in sweep.fits.epsilon if f.rows_left_out]
    assert sizes, "the figures sweep should have barrages left out of its fits"
    fig = figures.epsilon_vs_velocity_by_size(sweep)
    hollow = artists(fig, "left_out")
    assert sum(len(h.get_xdata()) for h in hollow) == sum(f.rows_left_out for f in sweep.fits.epsilon)
    assert all(h.get_markerfacecolor() == "none" for h in hollow)


def test_error_bars_are_standard_errors_of_the_seed_mean(sweep):
    rows = sweep.results.select(barrage=1.0, projectile_size=8.0, velocity_m_s=10.0)
    v, mean, err = figures.mean_and_error(rows["velocity_m_s"], rows["epsilon"])
    assert len(rows["epsilon"]) == 2 and v.tolist() == [10.0]
    assert err[0] == pytest.approx(abs(rows["epsilon"][0] - rows["epsilon"][1]) / 2)  # two seeds: |a - b| / 2


def test_epsilon_vs_velocity_by_size(sweep):
    fig = figures.epsilon_vs_velocity_by_size(sweep)
    sizes = [1, 2, 4, 8]
    assert len(artists(fig, "data")) == len(sizes)
    assert len(artists(fig, "fit")) == sum(sweep.fits.epsilon_fit("pca", "viscoelastic", n).has_line for n in sizes)
    assert [t for t in legend_texts(fig) if t.startswith("N = ")] == [f"N = {n}" for n in sizes]


def test_passivation_series(sweep):
    fig = figures.passivation(sweep)
    series = sweep.results.unique("target", "variant", "projectile_size", "velocity_m_s")
    data = artists(fig, "data")
    assert len(data) == len(series) == 12
    assert "cumulative projectile mass" in fig.axes[0].get_xlabel()
    # Monomers at 10 m/s: two barrages of 2 projectiles, so 2 then 4 monomer masses.
    (first,) = [d for d, key in zip(data, series) if key[2:] == (1.0, 10.0)]
    np.testing.assert_array_equal(first.get_xdata(), [2.0, 4.0])


def test_crossover_vs_size_with_power_law(sweep):
    fig = figures.crossover_vs_size(sweep)
    (data,) = artists(fig, "data")
    rising = [f for f in sweep.fits.epsilon if f.has_line and f.a_per_m_s > 0]
    np.testing.assert_array_equal(data.get_xdata(), [f.projectile_size for f in rising])
    np.testing.assert_allclose(data.get_ydata(), [f.v_AE_m_s for f in rising])
    assert fig.axes[0].get_xscale() == "log"
    power = sweep.fits.crossover[0]
    lines = artists(fig, "fit")
    assert len(lines) == (1 if power.has_power_law else 0)
    if power.has_power_law:
        n = lines[0].get_xdata()
        np.testing.assert_allclose(lines[0].get_ydata(), power.c_m_s * n ** power.p + power.d_m_s)
        assert any("N^{" in t for t in legend_texts(fig))


def test_cake_figure(cake_sweep):
    sweep = dustagg.read_sweep(cake_sweep)
    fig = figures.epsilon_vs_velocity(sweep)
    assert "cake" in fig.axes[0].get_title()
    (data,) = artists(fig, "data")
    assert len(data.get_xdata()) == 2  # 10 and 30 m/s
    assert len(artists(fig, "fit")) == int(sweep.fits.epsilon[0].has_line)


def test_epsilon_vs_cake_height_a_line_per_sweep_and_velocity_in_order_of_height(cake_sweep):
    sweep = dustagg.read_sweep(cake_sweep)
    # A second sweep: the same runs as a thinner cake listed first, to see the points put in order of height.
    rows = sweep.results
    thin = {name: np.concatenate([rows[name], rows[name]]) for name in rows}
    thin["target"] = np.concatenate([np.full(rows.rows, "thin"), rows["target"]])
    thin["cake_height_um"] = np.concatenate([0.5 * rows["cake_height_um"], rows["cake_height_um"]])
    thin["epsilon"] = np.concatenate([rows["epsilon"] + 1.0, rows["epsilon"]])
    other = dustagg.Sweep(cake_sweep, dustagg.Table(thin), sweep.fits)
    lines = artists(figures.epsilon_vs_cake_height([sweep, other]), "data")
    assert len(lines) == 4  # two sweeps, two velocities each
    for line, (of_sweep, v) in zip(lines, [(0, 10.0), (0, 30.0), (1, 10.0), (1, 30.0)]):
        # A target's point: the mean over its seeds (each seed its own cake) of height and epsilon.
        height, eps = rows.select(velocity_m_s=v)["cake_height_um"].mean(), rows.select(velocity_m_s=v)["epsilon"].mean()
        if of_sweep == 0:
            np.testing.assert_allclose(line.get_xdata(), [height])
            np.testing.assert_allclose(line.get_ydata(), [eps])
        else:
            np.testing.assert_allclose(line.get_xdata(), [0.5 * height, height])
            np.testing.assert_allclose(line.get_ydata(), [eps + 1.0, eps])


def test_epsilon_vs_cake_height_refuses_a_sweep_of_aggregates(cake_sweep, aggregate_sweep):
    with pytest.raises(ValueError, match="cake_height_um"):
        figures.epsilon_vs_cake_height([dustagg.read_sweep(cake_sweep), dustagg.read_sweep(aggregate_sweep)])


def test_a_sweep_without_fits_draws_points_only(aggregate_sweep, copy_of):
    partial = copy_of(aggregate_sweep)
    (partial / "fits.json").unlink()
    fig = figures.epsilon_vs_velocity(dustagg.read_sweep(partial))
    assert len(artists(fig, "data")) == 1 and artists(fig, "fit") == [] and artists(fig, "v_AE") == []


def test_accuracy_figures():
    # The benchmark's format (bench/accuracy.cpp: knob_point, solvers), with two dt points, one of them the
    # default, one Newton point whose sticking error is missing (null), and an exact solver (error 0).
    point = dict(error_restitution_1=1e-3, error_restitution_10=2e-3, error_restitution_60=3e-3,
                 error_sticking_velocity=4e-3, energy_residual=5e-4)
    accuracy = {"points": [dict(point, knob="dt", value="P_s/20", default=False, cost_s_per_simulated_us=1.0),
                           dict(point, knob="dt", value="P_s/40", default=True, cost_s_per_simulated_us=2.0),
                           dict(point, knob="newton", value="1", default=False, cost_s_per_simulated_us=1.5,
                                error_sticking_velocity=None)],
                "solvers": [{"solver": "newton", "max_relative_error": 0.0, "ns_per_solve": 30.0},
                            {"solver": "table N=64", "max_relative_error": 1e-4, "ns_per_solve": 5.0}]}
    dt = figures.accuracy_dt(accuracy)
    assert [len(d.get_xdata()) for d in artists(dt, "data")] == [2] * 5
    assert "default (P_s/40)" in legend_texts(dt)
    newton = figures.accuracy_newton(accuracy)
    assert len(artists(newton, "data")) == 3  # restitution at three speeds; no sticking point to draw
    solvers = figures.accuracy_solvers(accuracy)
    assert [d.get_ydata()[0] for d in artists(solvers, "data")] == [1e-17, 1e-4]


def test_save_figure_writes_every_format_atomically(sweep, tmp_path):
    paths = figures.save_figure(figures.epsilon_vs_velocity(sweep), tmp_path / "figures", "eps")
    assert [p.name for p in paths] == ["eps.pdf", "eps.svg", "eps.png"]
    assert paths[0].read_bytes().startswith(b"%PDF")
    assert b"<svg" in paths[1].read_bytes()[:2000]
    assert paths[2].read_bytes().startswith(b"\x89PNG")
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["eps.pdf", "eps.png", "eps.svg"]  # no staging left
    # The same figure gives the same bytes (no dates in the files).
    again = figures.save_figure(figures.epsilon_vs_velocity(sweep), tmp_path / "again", "eps", formats=("pdf", "svg"))
    assert [p.read_bytes() for p in again] == [p.read_bytes() for p in paths[:2]]


def test_fragment_sizes_by_class_per_projectile_monomer(sweep):
    fig = figures.fragment_sizes(sweep)
    sizes = figures.projectile_sizes(sweep)
    assert [a.get_title() for a in fig.axes] == [f"N = {n}" for n in sizes]
    # One panel's lines against the classes counted here: a fragment of s monomers is in the class from
    # 2^(bit_length(s) - 1); the largest target fragment of each run (the body) is left out.
    panel = fig.axes[sizes.index(8)]
    rows = sweep.results.select(barrage=1.0, projectile_size=8.0)
    drawn = [line for line in panel.get_lines() if line.get_gid() == "data"]
    expected = []
    for v in sorted(set(rows["velocity_m_s"])):
        series = rows.select(velocity_m_s=v)
        by_class = {}
        for text, n_p in zip(series["fragment_sizes"], series["projectile_monomers"]):
            for s in sorted(dustagg.fragment_sizes(text), reverse=True)[1:]:
                by_class[1 << (s.bit_length() - 1)] = by_class.get(1 << (s.bit_length() - 1), 0.0) + s / n_p / len(series["epsilon"])
        if by_class:
            expected.append((sorted(by_class), [by_class[k] for k in sorted(by_class)]))
    assert len(drawn) == len(expected)
    for line, (classes, mass) in zip(drawn, expected):
        np.testing.assert_array_equal(line.get_xdata(), classes)
        np.testing.assert_allclose(line.get_ydata(), mass)


def test_fragment_sizes_reads_the_size_pairs():
    assert dustagg.fragment_sizes("1097:1 3:1 1:2") == [1097, 3, 1, 1]
    assert dustagg.fragment_sizes("") == []
