"""`feedback = false` is the source paper's walker, unchanged by the pace and the
stance reflex that came after it: today's FMUs (FMI 2.0 and 3.0) walk a moving deck as the
FMU of revision 98f14a7, the last before them, did. The reference is that FMU's
walk (tests/python/reference/paper_walker_moving_deck.csv.gz, written by
reference/make_paper_walker_reference.py, whose `walk` drives both): 10 s on a deck
moving 3 mm at 2 Hz vertically and 5 mm at 1 Hz laterally, the inputs set at the
start of every 1 ms step."""

import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(HERE, "reference"))
from make_paper_walker_reference import COLUMNS, REFERENCE, read_reference, walk  # noqa: E402

TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
FMUS = {v: os.path.join(TARGET, "fmu", f"walker3d-{v}.fmu") for v in ("fmi2", "fmi3")}
FORCES = ["Fx", "Fy", "Fz", "Fz_left", "Fz_right"]
POSITIONS = ["px_left", "px_right", "com_x", "com_z"]


@pytest.fixture(scope="module")
def reference():
    assert os.path.isfile(REFERENCE), (
        f"the paper walker's reference {REFERENCE} is missing: build the FMU of revision 98f14a7 and run "
        "tests/python/reference/make_paper_walker_reference.py on its FMI 2.0 FMU (tests/python/reference/README.md)"
    )
    table = np.array(read_reference())
    assert table.shape == (10_001, 1 + len(COLUMNS))
    return table


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_feedback_off_is_the_paper_walker_on_a_moving_deck(reference, version):
    assert os.path.exists(FMUS[version]), "build the FMUs first: cargo run --release -p fmu_build"
    today = np.array(walk(FMUS[version]))
    assert today.shape == reference.shape and np.array_equal(today[:, 0], reference[:, 0])
    columns = {name: i + 1 for i, name in enumerate(COLUMNS)}
    force = max(np.max(np.abs(today[:, columns[n]] - reference[:, columns[n]])) for n in FORCES)
    position = max(np.max(np.abs(today[:, columns[n]] - reference[:, columns[n]])) for n in POSITIONS)
    print(f"{version}: max difference from 98f14a7 {force:.3g} N (forces), {position:.3g} m (positions)")
    assert np.max(np.abs(reference[:, columns["Fz"]])) > 1000.0  # it walks: 1598 N peaks
    # Measured 2.76e-8 N, both FMUs: more than 5e-9 N, from how the same model is
    # integrated since 98f14a7, not from the model. The integrator's largest step is 20
    # ms (was 50 ms; 2.5e-8 N alone), the touchdown event function subtracts in another
    # order (4.4e-8 N alone: 2.4e-10 N at t = 0 through the periodic solve), and the apex
    # event is on the deck's low-passed vertical velocity (8.2e-9 N alone). With the
    # three undone, today's walk is the reference's to the bit; the walker without
    # feedback grows a difference some 6000 times over the 10 s.
    assert force < 5e-9, f"{force:.3g} N from the walk of 98f14a7"
    assert position < 1e-11, f"{position:.3g} m"  # measured 3.5e-12 m (com_x)
