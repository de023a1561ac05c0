"""The lateral lock-in study (examples/lateral_lockin.py): the walker's
effective lateral damping identified on a prescribed sway, and a lateral mode carrying
N walkers that sways away above the critical number and dies out below it.

Each check sets the study's numbers against an independent route: a synthetic force of
known damping and mass through the same identification, the FMU's own energy output
(deck_work) against the force-velocity integral, the mode's stepping against its closed
forms, and the growth rate of the coupled sway against -(c + N c_p) / 2M from the
walker's c_p measured here. Tolerances are 10-100x the errors measured (in each
docstring)."""

import math
import os
import sys

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
FMUS = {v: os.path.join(TARGET, "fmu", f"walker3d-{v}.fmu") for v in ("fmi2", "fmi3")}
sys.path.insert(0, os.path.join(ROOT, "examples"))

import lateral_lockin as lockin  # noqa: E402
from hsi.pedestrian import Pedestrian, PedestrianError  # noqa: E402

GAIT = 2.0 / 1.8  # s, the default walker's gait cycle (two steps at f_step = 1.8 Hz)


def fmu(version="fmi3"):
    assert os.path.exists(FMUS[version]), "build the FMUs first: cargo run --release -p fmu_build"
    return FMUS[version]


@pytest.fixture(params=["fmi2", "fmi3"])
def version(request):
    fmu(request.param)
    return request.param


# ---------------------------------------------------------------------------------
# 1. The identification on a force of known damping and mass


def test_identification_recovers_a_known_damper_and_mass():
    """A synthetic force on the structure F = -c v + m w^2 d (a damper c and a mass m
    riding on the deck, c = -350 Ns/m, m = 15 kg) plus a harmonic of 40 N at 2w, over
    the whole cycles after 6 s of a 30 s, 1 ms record at 1.03 Hz and 5 mm: the
    identification returns c within 0.5 Ns/m and m within 0.005 kg (measured 0.012
    Ns/m and 7e-5 kg: the window is whole cycles to the 1 ms grid). Half a cycle more
    and the harmonic leaks in (measured 6.4 Ns/m and 1.6 kg), hence whole cycles.
    With white noise of 20 N rms added, c is off by the noise's share only: within
    4 sigma of the closed form sigma = 2 s_F / (A w sqrt(2 n)), n samples (5.8 Ns/m;
    measured 6.9 Ns/m with this seed)."""
    f, amplitude, dt, c, m = 1.03, 5e-3, 1e-3, -350.0, 15.0
    omega = 2 * math.pi * f
    t = np.arange(30001) * dt
    d, v = amplitude * np.sin(omega * t), amplitude * omega * np.cos(omega * t)
    force = -c * v + m * omega**2 * d + 40.0 * np.cos(2 * omega * t + 0.3)
    i0, i1, cycles = lockin.whole_cycles(t.size, dt, f, settle=6.0)
    assert abs((i1 - i0) * dt - cycles / f) < dt and i0 * dt >= 6.0 - 1e-12
    assert abs(lockin.effective_damping(force[i0:i1], v[i0:i1], dt, omega, amplitude) - c) < 0.5
    assert abs(lockin.effective_mass(force[i0:i1], d[i0:i1], dt, omega, amplitude) - m) < 0.005
    half = int(round(0.5 / f / dt))
    assert abs(lockin.effective_damping(force[i0 : i1 + half], v[i0 : i1 + half], dt, omega, amplitude) - c) > 3.0
    assert abs(lockin.effective_mass(force[i0 : i1 + half], d[i0 : i1 + half], dt, omega, amplitude) - m) > 0.5

    noise = np.random.default_rng(9).normal(0.0, 20.0, t.size)
    sigma = 2 * 20.0 / (amplitude * omega) / math.sqrt(2 * (i1 - i0))
    noisy = lockin.effective_damping(force[i0:i1] + noise[i0:i1], v[i0:i1], dt, omega, amplitude)
    assert abs(noisy - c) < 4 * sigma


def test_damping_from_work_is_that_of_a_damper():
    """A damper c on the deck takes c pi w A^2 from the deck a cycle, that is the work
    the deck does on it: damping_from_work(n c pi w A^2, n) = c to rounding."""
    c, omega, amplitude, cycles = -420.0, 2 * math.pi * 0.8, 0.01, 17
    work = cycles * c * math.pi * omega * amplitude**2
    assert abs(lockin.damping_from_work(work, cycles, omega, amplitude) - c) < 1e-9


# ---------------------------------------------------------------------------------
# 2. The walker: forces against the FMU's energy output


def test_damping_from_the_forces_equals_that_from_deck_work(version):
    """One walker (feedback on) on a deck swaying 5 mm at 1.2 Hz, 16 s, the cycles after
    4 s: c_p from the sampled force -Fy against v (what a master sees) and from the
    FMU's deck_work output (the work the deck did on the walker, integrated inside the
    steps) agree within 5 Ns/m (measured 0.05 Ns/m, the 1 ms sampling of the force;
    the same to the bit for FMI 2.0 and 3.0). c_p itself is far from zero (-152 Ns/m),
    so the agreement is not that of two zeros: the walker feeds the sway."""
    run = lockin.prescribed_sway(1.2, 5e-3, duration=16.0, settle=4.0, path=fmu(version))
    assert run["fell"] is None, run["fell"]
    assert abs(run["c"] - run["c_work"]) < 5.0, (run["c"], run["c_work"])
    assert run["c"] < -50.0
    assert 1.6 < run["step_frequency"] < 2.0  # it walks on at about its 1.8 Hz


# ---------------------------------------------------------------------------------
# 3. The lateral mode


def test_mode_step_follows_the_closed_forms():
    """The exact stepping of M y'' + c y' + K y = F against closed forms over 20 s in
    1 ms steps (Millennium Bridge defaults): released from 5 mm under a constant 100 N,
    y = F/K + (y0 - F/K) e^(-zeta w t) (cos w_d t + zeta w / w_d sin w_d t); and under
    the ramp F = r t from the ramp's own particular solution y = (r/K)(t - c/K), which
    it must stay on (2e-4 m after 20 s). Errors below 1e-14 m and 1e-16 m (measured
    3e-16 m and 1.2e-18 m)."""
    mode = lockin.Mode()
    dt, n, y0, force = 1e-3, 20000, 5e-3, 100.0
    beam = lockin.LateralMode(mode, dt, y0=y0)
    t = np.arange(n + 1) * dt
    y = [y0] + [beam.step(force, force)[0] for _ in range(n)]
    w, z = mode.omega, mode.zeta
    wd = w * math.sqrt(1 - z * z)
    static = force / mode.stiffness
    closed = static + (y0 - static) * np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t))
    assert np.max(np.abs(np.array(y) - closed)) < 1e-14

    r, k = 50.0, mode.stiffness
    beam = lockin.LateralMode(mode, dt, y0=-r * mode.damping / k**2, v0=r / k)
    y = [beam.step(r * t[i], r * t[i + 1])[0] for i in range(n)]
    assert np.max(np.abs(np.array(y) - r / k * (t[1:] - mode.damping / k))) < 1e-16


def test_growth_rate_of_a_known_envelope():
    """growth_rate of y = 3 mm e^(0.021 t) cos(2 pi 1.03 t + 0.4) sampled at 1 ms returns
    0.021 /s within 3e-6 (measured 6e-8: the extremes' times are on the 1 ms grid)."""
    t = np.arange(40001) * 1e-3
    y = 3e-3 * np.exp(0.021 * t) * np.cos(2 * math.pi * 1.03 * t + 0.4)
    assert abs(lockin.growth_rate(t, y, t_from=1.0) - 0.021) < 3e-6


def test_dallard_number_is_twice_the_antinode_number():
    """Dallard et al.'s N = 8 pi zeta f M / k for walkers spread along a sine mode is
    2 c / k (the mean of sin^2 is 1/2), twice the antinode number c / k: 73.3 with
    k = 300 Ns/m on the default mode (c = 11 kNs/m)."""
    mode = lockin.Mode()
    assert abs(lockin.dallard_critical_number(mode, 300.0) - 2 * 11e3 / 300.0) < 1e-9
    assert abs(lockin.antinode_critical_number(mode, -300.0) - 11e3 / 300.0) < 1e-9
    assert lockin.antinode_critical_number(mode, 10.0) == math.inf


def test_sign_changes_interpolate_linearly():
    """Zeros of the straight lines between grid points, a NaN point (all fell) skipped:
    100 -> -100 between 0.5 and 0.6 Hz crosses at 0.55 Hz, -100 -> 50 between 0.6 and
    0.8 Hz at 0.6 + 0.2 * 100 / 150 Hz."""
    zeros = lockin.sign_changes([0.5, 0.6, 0.7, 0.8], [100.0, -100.0, math.nan, 50.0])
    assert zeros == pytest.approx([0.55, 0.6 + 0.2 * 100.0 / 150.0], abs=1e-12)


# ---------------------------------------------------------------------------------
# 4. The coupled mode: decays below the critical number, grows above


def test_coupled_sway_decays_below_and_grows_above_the_critical_number():
    """The walker's c_p at 1.03 Hz and 2, 5 and 10 mm (four walkers stepping on evenly
    in a gait cycle, 20 s each; measured -98.3, -98.1 and -97.6 Ns/m) sets a mode at
    1.03 Hz with M = 10 t and c = 3 |c_p(5 mm)|: the critical number at the antinode
    is 3. Released from 5 mm, one walker lets the sway decay and four make it grow,
    each at the rate -(c + N c_p) / 2M with c_p at the run's mean amplitude, within
    20 % (measured -0.0104 against -0.0098 /s and +0.0046 against +0.0049 /s: 6 %
    off, the walker's own force at half its step frequency beating with the mode's
    over the 40 s)."""
    path = fmu()
    points = [
        lockin.damping_point(1.03, a, 4, GAIT, duration=20.0, settle=6.0, path=path)[0] for a in (2e-3, 5e-3, 1e-2)
    ]
    assert all(p["fell"] == 0 and p["c"] < -50.0 for p in points), [p["c"] for p in points]
    mode = lockin.Mode(1.03, 10e3, 3 * abs(points[1]["c"]))
    rates = {}
    for walkers in (1, 4):
        run = lockin.coupled_run(mode, walkers, 40.0, 5e-3, path=path, gait_period=GAIT)
        assert run["fell"] is None, run["fell"]
        rates[walkers] = lockin.growth_rate(run["time"], run["y"], t_from=GAIT + 2.0)
        _, sizes = lockin.extremes(run["time"], run["y"], GAIT + 2.0)
        c_p = lockin.damping_at(points, True, 1.03, float(np.exp(np.mean(np.log(sizes)))))
        predicted = lockin.predicted_rate(mode, walkers, c_p)
        assert abs(rates[walkers] / predicted - 1) < 0.2, (walkers, rates[walkers], predicted)
    assert rates[1] < -0.005 and rates[4] > 0.0025


# ---------------------------------------------------------------------------------
# 5. The script


class FallsAtFive(Pedestrian):
    """A walker whose FMU step fails at t = 5 s when it stepped on at t_start > 0, as a
    walker that lost its footing does (the error the FMU's discard raises)."""

    def step(self, t, h):
        if self.get(["t_start"])[0] > 0 and t >= 5.0:
            raise PedestrianError(f"doStep at t = {t:.6f} s failed", [("logStatusError", "lost its footing")])
        super().step(t, h)


def test_a_fall_is_marked_and_the_point_goes_on():
    """Of two walkers at a point, the one that falls is marked with the FMU's message
    and left out; the point's c_p is that of the other, computed as if alone."""
    path = fmu()
    point, runs = lockin.damping_point(1.2, 5e-3, 2, GAIT, duration=10.0, settle=3.0, path=path, walker=FallsAtFive)
    assert (point["walked"], point["fell"]) == (1, 1)
    assert runs[0]["fell"] is None and "lost its footing" in runs[1]["fell"] and math.isnan(runs[1]["c"])
    alone = lockin.prescribed_sway(1.2, 5e-3, duration=10.0, settle=3.0, path=path)
    assert point["c"] == alone["c"]


def test_script_writes_its_tables_and_figure(tmp_path, capsys):
    """A small study end to end: the CSVs hold the grid with the mode's frequency
    added, each point's c_p is the mean of its runs in runs.csv, the summary's
    critical number is c / (-c_p) at 1.03 Hz from damping.csv, and the PNG is one."""
    out = tmp_path / "lockin"
    code = lockin.main(["--frequencies", "0.8,1.2", "--amplitudes", "5", "--phases", "2", "--duration", "10",
                        "--settle", "3", "--feedback", "on", "--walkers", "2", "--coupled-duration", "6",
                        "--fmu", fmu(), "--out", str(out)])  # fmt: skip
    assert code == 0
    printed = capsys.readouterr().out
    points = read_csv(out / "damping.csv")
    runs = read_csv(out / "runs.csv")
    assert [float(p["frequency"]) for p in points] == [0.8, 1.03, 1.2]
    for p in points:
        mine = [float(r["c"]) for r in runs if r["frequency"] == p["frequency"]]
        assert len(mine) == 2 and abs(float(p["c"]) - np.mean(mine)) < 1e-3 * max(1.0, abs(float(p["c"])))
    c_mode = float(points[1]["c"])
    assert c_mode < 0
    assert f"critical number at the antinode, c / (-c_p) with c_p at 5 mm: {11e3 / -c_mode:.1f}" in printed
    assert (out / "coupled.csv").exists()
    assert (out / "lockin.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def read_csv(path):
    import csv

    with open(path) as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--amplitudes", "-1"], "--amplitudes must be positive"),
        (["--frequencies", "1.5:0.5:0.1"], "stop >= start"),
        (["--phases", "0"], "--phases must be at least 1"),
        (["--set", "t_start=3"], "set by the study"),
    ],
)
def test_bad_options_exit_with_a_message(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_:
        lockin.main(argv)
    assert exit_.value.code == 2
    assert message in capsys.readouterr().err


def test_missing_fmu_exits_with_a_message(tmp_path):
    with pytest.raises(SystemExit) as exit_:
        lockin.main(["--fmu", str(tmp_path / "none.fmu"), "--out", str(tmp_path)])
    assert "no walker FMU" in str(exit_.value.code)
