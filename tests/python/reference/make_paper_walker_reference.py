"""Writes paper_walker_moving_deck.csv.gz: the source paper's walker (the FMU of
revision 98f14a7, before the pace and the stance reflex; `feedback = false`) on a
deck moving 3 mm at 2 Hz vertically and 5 mm at 1 Hz laterally, for
tests/python/test_paper_walker.py to hold today's FMUs to.

    python tests/python/reference/make_paper_walker_reference.py OLD_FMI2_FMU

with OLD_FMI2_FMU the FMI 2.0 FMU built at 98f14a7 (`cargo run --release -p
fmu_build` in a worktree of that revision). `walk` is also the test's driver: the same
calls on both FMUs, through fmpy."""

import gzip
import math
import os
import shutil
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "paper_walker_moving_deck.csv.gz")
STEP = 1e-3  # s, the communication step
STEPS = 10_000  # 10 s
COLUMNS = ["Fx", "Fy", "Fz", "Fz_left", "Fz_right", "px_left", "px_right", "com_x", "com_z"]


def deck(t):
    """The deck's motion at t: 3 mm at 2 Hz vertically, 5 mm at 1 Hz laterally."""
    wz, wy = 2 * math.pi * 2.0, 2 * math.pi * 1.0
    return {
        "deck_dz": 0.003 * math.sin(wz * t),
        "deck_vz": 0.003 * wz * math.cos(wz * t),
        "deck_dy": 0.005 * math.sin(wy * t),
        "deck_vy": 0.005 * wy * math.cos(wy * t),
    }


def walk(path):
    """The walker of the FMU at `path` (FMI 2.0 or 3.0) with feedback = false and every
    other start value its default, the deck inputs set at the start of each 1 ms step
    from t = 0. Returns the rows [t, *COLUMNS] at t = 0 and after each step."""
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(path)
    args = dict(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="paper_walker")  # fmt: skip
    if md.fmiVersion.startswith("2"):
        fmu = FMU2Slave(**args)
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        get, set_ = fmu.getReal, fmu.setReal
    else:
        fmu = FMU3Slave(**args)
        fmu.instantiate()
        fmu.enterInitializationMode(startTime=0.0)
        get, set_ = fmu.getFloat64, fmu.setFloat64
    fmu.setBoolean([vr["feedback"]], [False])
    fmu.exitInitializationMode()
    outputs = [vr[name] for name in COLUMNS]
    rows = [[0.0] + list(get(outputs))]
    try:
        for k in range(STEPS):
            t = k * STEP
            inputs = deck(t)
            set_([vr[name] for name in inputs], list(inputs.values()))
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            rows.append([(k + 1) * STEP] + list(get(outputs)))
    finally:
        fmu.terminate()
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return rows


def read_reference(path=REFERENCE):
    """The reference's rows [t, *COLUMNS], as written (repr: every bit)."""
    with gzip.open(path, "rt") as f:
        header = f.readline().strip().split(",")
        if header != ["time"] + COLUMNS:
            raise ValueError(f"{path}: columns {header}, expected {['time'] + COLUMNS}")
        return [[float(x) for x in line.split(",")] for line in f]


def main(argv):
    if len(argv) != 2 or not os.path.isfile(argv[1]):
        sys.exit(f"usage: {os.path.basename(argv[0])} OLD_FMI2_FMU (the FMI 2.0 FMU built at revision 98f14a7)")
    rows = walk(argv[1])
    with gzip.GzipFile(REFERENCE, "wb", mtime=0) as raw:  # no timestamp: the same walk, the same file
        raw.write((",".join(["time"] + COLUMNS) + "\n").encode())
        for row in rows:
            raw.write((",".join(repr(x) for x in row) + "\n").encode())
    print(f"wrote {REFERENCE}: {len(rows)} rows, {os.path.getsize(REFERENCE)} bytes")


if __name__ == "__main__":
    main(sys.argv)
