"""`walker3d correlate` against scipy: a synthetic fits.json with seeded random values in
every field the command reads (one fit without a gait, one without a measured speed),
and every r and p of its correlations.csv compared with scipy.stats.pearsonr over the
same fits. Also: a constant quantity is reported as undefined, never as NaN, and bad
input files are refused with their name."""

import csv
import json
import os
import subprocess
import warnings

import numpy as np
import pytest
from scipy import stats

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
WALKER3D = os.path.join(TARGET, "release", "walker3d")

# Every name of `--quantities`, and where the command reads it.
SOURCES = {
    "speed": ("measured", "speed"),
    "step_frequency": ("measured", "step_frequency"),
    "step_length": ("measured", "step_length"),
    "k": ("parameters", "k"),
    "zeta": ("parameters", "zeta"),
    "alpha0": ("parameters", "alpha0"),
    "lateral_offset": ("gait", "lateral_offset"),
    "theta_dot0": ("gait", "theta_dot0"),
    "phi_dot0": ("gait", "phi_dot0"),
    "theta0": ("gait", "theta0"),
    "phi0": ("gait", "phi0"),
    "l0": ("parameters", "l0"),
    "R": ("parameters", "R"),
    "mass": ("measured", "mass"),
    "model_speed": ("gait", "speed"),
}
DEFAULT = list(SOURCES)[:9]
PARAMETERS = ["m", "k", "zeta", "l0", "R", "alpha0", "f_step", "theta0", "phi0", "theta_dot0", "phi_dot0", "g"]


def synthetic_fits(count=13, seed=8, constant_zeta=False):
    """Fits as `walker3d fit` writes them, with random values in every field read; fit 4
    has no gait and fit 7 no measured speed (nor step length)."""
    rng = np.random.default_rng(seed)
    fits = []
    for i in range(count):
        frequency = rng.uniform(1.6, 2.6)
        speed = 0.6 * frequency + rng.normal(0, 0.1)
        parameters = dict(zip(PARAMETERS, rng.uniform(0.1, 1.0, len(PARAMETERS))))
        parameters.update(k=rng.uniform(1.5e4, 4e4), zeta=0.0 if constant_zeta else rng.uniform(0, 0.1))
        parameters.update(f_step=frequency, theta0=0.04)
        gait = {
            name: float(rng.normal())
            for name in ["speed", "step_length", "step_width", "apex_length", "theta0", "phi0"]
        }
        gait.update(
            lateral_offset=rng.uniform(0.005, 0.045),
            theta_dot0=rng.exponential(0.1),
            phi_dot0=-rng.uniform(15, 60),
        )
        measured = {
            "speed": None if i == 7 else speed,
            "step_frequency": frequency,
            "step_length": None if i == 7 else speed / frequency,
            "mass": rng.uniform(50, 95),
        }
        fits.append(
            {
                "trial": f"synthetic_{i:02}",
                "parameters": [[name, float(v)] for name, v in parameters.items()],
                "fitness": 0.05,
                "gait": None if i == 4 else gait,
                "measured": measured,
            }
        )
    return fits


def value(fit, name):
    where, field = SOURCES[name]
    if where == "parameters":
        return dict(fit["parameters"])[field]
    return fit[where][field]


def correlate(tmp_path, fits, *args):
    path = tmp_path / "fits.json"
    path.write_text(json.dumps(fits))
    out = tmp_path / "out"
    run = subprocess.run(
        [WALKER3D, "correlate", "--fits", str(path), "--out", str(out), *args],
        capture_output=True,
        text=True,
    )
    return run, out


def rows(out):
    with open(out / "correlations.csv") as f:
        return list(csv.DictReader(f))


def scipy_pearson(fits, a, b):
    pairs = [
        (value(f, a), value(f, b))
        for f in fits
        if f["gait"] is not None and value(f, a) is not None and value(f, b) is not None
    ]
    x, y = np.array(pairs).T
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy warns on a constant input, and gives NaN
        result = stats.pearsonr(x, y)
    return len(pairs), result.statistic, result.pvalue


@pytest.mark.parametrize("quantities", [DEFAULT, list(SOURCES)], ids=["default", "every quantity"])
def test_every_r_and_p_is_scipy_s(tmp_path, quantities):
    """Measured: r within 3.1e-16 of scipy's and p within 8.8e-15 (4.4e-15 for the default
    nine); asserted 3e-14 and 5e-13."""
    fits = synthetic_fits()
    args = [] if quantities == DEFAULT else ["--quantities", ",".join(quantities)]
    run, out = correlate(tmp_path, fits, *args)
    assert run.returncode == 0, run.stderr
    assert "synthetic_04 skipped" in run.stdout, "the fit without a gait is named"
    table = rows(out)
    expected_pairs = [(a, b) for i, a in enumerate(quantities) for b in quantities[i + 1 :]]
    assert [(r["a"], r["b"]) for r in table] == expected_pairs, "one row per pair, in order"
    for row in table:
        n, r, p = scipy_pearson(fits, row["a"], row["b"])
        assert int(row["n"]) == n, row
        # theta0 of the gait is random here, so nothing is constant.
        assert abs(float(row["r"]) - r) < 3e-14, (row, r)
        assert abs(float(row["p"]) - p) < 5e-13, (row, p)
    assert {int(r["n"]) for r in table} == {11, 12}, "the fit without a speed drops out of its pairs only"
    spread = [float(r["r"]) for r in table]
    assert max(spread) > 0.5 and min(spread) < 0.0, "the synthetic data correlate both ways"
    for png in ["heatmap.png", "scatter_matrix.png"]:
        assert os.path.getsize(out / png) > 20_000, png


def test_a_constant_quantity_is_reported_undefined_not_nan(tmp_path):
    fits = synthetic_fits(constant_zeta=True)
    run, out = correlate(tmp_path, fits)
    assert run.returncode == 0, run.stderr
    assert "zeta is constant" in run.stdout
    assert "nan" not in run.stdout.lower()
    text = (out / "correlations.csv").read_text()
    assert "nan" not in text.lower()
    for row in rows(out):
        n, r, p = scipy_pearson(fits, row["a"], row["b"])
        if "zeta" in (row["a"], row["b"]):
            assert np.isnan(r), "scipy has no r either"
            assert (row["r"], row["p"]) == ("undefined", "undefined"), row
            assert int(row["n"]) == n
        else:
            assert abs(float(row["r"]) - r) < 3e-14, row  # the rest as above


def test_bad_input_is_refused_with_its_name(tmp_path):
    missing = tmp_path / "none.json"
    run = subprocess.run([WALKER3D, "correlate", "--fits", str(missing)], capture_output=True, text=True)
    assert run.returncode != 0 and "none.json" in run.stderr, run.stderr

    run, _ = correlate(tmp_path, synthetic_fits()[2:5])  # fit 4 of the three has no gait
    assert run.returncode != 0 and "2 fits with a gait (1 without)" in run.stderr, run.stderr

    path = tmp_path / "broken.json"
    path.write_text('[{"trial": ')
    run = subprocess.run([WALKER3D, "correlate", "--fits", str(path)], capture_output=True, text=True)
    assert run.returncode != 0 and "broken.json is not valid JSON" in run.stderr, run.stderr

    run, _ = correlate(tmp_path, synthetic_fits(), "--quantities", "speed,stiffness")
    assert run.returncode != 0 and "stiffness" in run.stderr, run.stderr
