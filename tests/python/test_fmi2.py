"""The FMI 2.0 FMU through fmpy: validation, results against the native walker,
parameters and deck inputs that act as the physics says, results independent of
the communication step, and bad values refused with a message, never a crash."""

import csv
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
FMU = os.path.join(TARGET, "fmu", "walker3d-fmi2.fmu")
WEIGHT = 80 * 9.81


def simulate(stop=2.0, step=1e-3, **kwargs):
    return simulate_fmu(FMU, stop_time=stop, step_size=step, output_interval=step, **kwargs)


def test_fmu_validates_clean():
    assert validate_fmu(FMU) == []


def test_fmu_results_equal_the_native_walker():
    out = os.path.join(TARGET, "pytest-walk")
    walk = os.path.join(TARGET, "release", "walk")
    subprocess.run([walk, "--duration", "2", "--dt", "0.001", "--out", out], check=True, capture_output=True)
    with open(os.path.join(out, "forces.csv")) as f:
        native = list(csv.DictReader(f))
    result = simulate(output=["Fz", "Fy_left", "px_right", "com_x"])
    assert len(result) == len(native)
    for name in ["Fz", "Fy_left", "px_right", "com_x"]:
        fmu = result[name]
        ref = np.array([float(row[name]) for row in native])
        # The shared library and the walk binary agree to the last bits for the first
        # tens of steps, then ulp-level differences grow to ~1e-12 of the signal.
        assert np.max(np.abs(fmu - ref)) <= 1e-11 * max(1.0, np.max(np.abs(ref))), name


def per_foot_peak(result):
    return max(result["Fz_left"].max(), result["Fz_right"].max()) / WEIGHT


def test_stiffer_legs_give_higher_vertical_peaks():
    soft = simulate(stop=4.0, start_values={"k": 17500.0}, output=["Fz_left", "Fz_right"])
    stiff = simulate(stop=4.0, start_values={"k": 22500.0}, output=["Fz_left", "Fz_right"])
    assert per_foot_peak(stiff) > per_foot_peak(soft) + 0.01


def test_step_frequency_and_start_angle_change_the_walk():
    slow = simulate(stop=4.0, start_values={"f_step": 1.7}, output=["step_count"])
    fast = simulate(stop=4.0, start_values={"f_step": 2.1}, output=["step_count"])
    assert fast["step_count"][-1] > slow["step_count"][-1]
    planar = simulate(start_values={"phi0": 0.0, "phi_dot0": 0.0}, output=["Fy"])
    assert np.all(planar["Fy"] == 0.0)


def test_deck_motion_is_an_input():
    t = np.arange(0.0, 2.001, 1e-3)
    w = 2 * np.pi * 2.0
    signals = np.zeros(len(t), dtype=[("time", float), ("deck_dz", float), ("deck_vz", float)])
    signals["time"] = t
    signals["deck_dz"] = 0.002 * np.sin(w * t)
    signals["deck_vz"] = 0.002 * w * np.cos(w * t)
    moving = simulate(input=signals, output=["Fz"])
    still = simulate(output=["Fz"])
    assert np.max(np.abs(moving["Fz"] - still["Fz"])) > 1.0


def test_results_do_not_depend_on_the_communication_step():
    fine = simulate(step=1e-3, output=["Fz", "Fx_left"])
    coarse = simulate(step=1e-2, output=["Fz", "Fx_left"])
    common = fine[::10]
    assert len(common) == len(coarse)
    for name in ["Fz", "Fx_left"]:
        assert np.max(np.abs(common[name] - coarse[name])) / WEIGHT < 1e-6


BAD_VALUES = r'''
import sys
from fmpy import simulate_fmu
from fmpy.model_description import read_model_description
fmu = sys.argv[1]
md = read_model_description(fmu)
failures = []
for v in md.modelVariables:
    if v.causality != "parameter" or v.type != "Real":
        continue
    lo, hi = float(v.min), float(v.max)
    for value in [float("nan"), float("inf"), lo - 0.01 * (hi - lo) - 1.0, hi + 0.01 * (hi - lo) + 1.0]:
        messages = []
        def logger(env, name, status, category, message):
            messages.append(message.decode())
        try:
            simulate_fmu(fmu, stop_time=0.01, step_size=1e-3, start_values={v.name: value}, logger=logger)
            failures.append(f"{v.name}={value} was accepted")
        except Exception:
            if not any(v.name in m for m in messages):
                failures.append(f"{v.name}={value}: no message names it: {messages}")
print("\n".join(failures))
print("checked")
'''


def test_bad_parameter_values_are_refused_with_a_message_and_no_crash():
    done = subprocess.run([sys.executable, "-c", BAD_VALUES, FMU], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[-1] == "checked"
    assert lines[:-1] == [] or lines[:-1] == [""], "\n".join(lines[:-1])
