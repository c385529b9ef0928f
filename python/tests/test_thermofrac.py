"""The Python package against the command line: the same numbers bit for bit, the
same messages, the CSV's columns, plans and stores, and interruption."""

import csv
import io
import json
import math
import os
import re
import signal
import subprocess
import threading
import time
import _thread
from pathlib import Path

import numpy as np
import pytest

import thermofrac

ROOT = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("THERMOFRAC_BIN", ROOT / "target" / "release" / "thermofrac"))
# Wall-clock fields differ from run to run; everything else must be identical.
TIMINGS = {"factor_seconds", "solve_seconds", "wall_seconds"}


def cli(*args, check=True):
    if not BINARY.exists():
        pytest.skip(f"the command line is not built ({BINARY}); run cargo build --release")
    out = subprocess.run([str(BINARY), *args], capture_output=True, text=True)
    if check:
        assert out.returncode == 0, out.stderr
    return out


def cli_json(*args):
    return json.loads(cli(*args, "--format", "json").stdout)


def without_timings(samples):
    return [{k: v for k, v in s.items() if k not in TIMINGS} for s in samples]


@pytest.mark.parametrize(
    "command, python, flags",
    [
        ("modulus", dict(size=12, porosity=0.2, samples=5, seed=3), ["--size", "12", "--porosity", "0.2", "--samples", "5", "--seed", "3"]),
        (
            "strength",
            dict(size=16, porosity=0.1, samples=4, seed=7, thresholds="uniform:0.2"),
            ["--size", "16", "--porosity", "0.1", "--samples", "4", "--seed", "7", "--thresholds", "uniform:0.2"],
        ),
        (
            "lifetime",
            dict(size=10, porosity=0.1, samples=4, seed=2, force=0.2, kt=0.02, with_strength=True),
            ["--size", "10", "--porosity", "0.1", "--samples", "4", "--seed", "2", "--force", "0.2", "--kt", "0.02", "--with-strength"],
        ),
        (
            "strength",
            dict(geometry="cubic", size=5, porosity=0.1, samples=3, stiffness="log-uniform:1"),
            ["--geometry", "cubic", "--size", "5", "--porosity", "0.1", "--samples", "3", "--stiffness", "log-uniform:1"],
        ),
        ("lifetime", dict(geometry="bundle", size=200, samples=3, force=0.5, kt=0.05), ["--geometry", "bundle", "--size", "200", "--samples", "3", "--force", "0.5", "--kt", "0.05"]),
        (
            "lifetime",
            dict(size=10, porosity=0.1, samples=4, force=0.2, kt=0.01, noise_variance="2kt"),
            ["--size", "10", "--porosity", "0.1", "--samples", "4", "--force", "0.2", "--kt", "0.01", "--noise-variance", "2kt"],
        ),
    ],
)
def test_results_equal_the_command_lines_bit_for_bit(command, python, flags):
    result = getattr(thermofrac, command)(threads=2, **python)
    document = cli_json(command, *flags, "--threads", "2")
    assert without_timings(result.samples) == without_timings(document["samples"])
    assert result.parameters == document["parameters"]
    for quantity in ("modulus", "critical_force", "lifetime"):
        if quantity in result.columns:
            expected = [math.nan if s[quantity] is None else s[quantity] for s in document["samples"]]
            assert np.array_equal(getattr(result, quantity), np.array(expected), equal_nan=True)


def test_the_table_has_the_csv_columns_and_types():
    result = thermofrac.lifetime(size=8, porosity=0.1, samples=3, force=0.2, kt=0.02)
    header = next(csv.reader(io.StringIO(cli("lifetime", "--size", "8", "--porosity", "0.1", "--samples", "3", "--force", "0.2", "--kt", "0.02", "--format", "csv").stdout)))
    frame = result.to_pandas()
    assert list(frame.columns) == header == result.columns
    assert len(frame) == 3
    assert frame["seed"].dtype == np.uint64 and frame["censored"].dtype == bool
    assert frame["lifetime"].dtype == np.float64 and frame["thermal_breaks"].dtype == np.int64
    assert result.summary["lifetime"]["n"] == 3
    with pytest.raises(AttributeError):
        result.no_such_quantity


def test_the_results_do_not_depend_on_the_thread_count():
    one = thermofrac.strength(size=16, porosity=0.15, samples=6, threads=1)
    two = thermofrac.strength(size=16, porosity=0.15, samples=6, threads=2)
    assert np.array_equal(one.critical_force, two.critical_force)
    assert np.array_equal(one.seed, two.seed)


def cli_message(*args):
    out = cli(*args, check=False)
    assert out.returncode == 2, out.stderr
    return out.stderr.strip().removeprefix("error: ")


def test_a_bad_value_raises_value_error_with_the_command_lines_message():
    # Rules checked on the scenario: the same sentence, the flag named as Python's keyword.
    with pytest.raises(ValueError) as e:
        thermofrac.strength(size=2)
    assert str(e.value) == cli_message("strength", "--size", "2").replace("--size", "size")
    with pytest.raises(ValueError) as e:
        thermofrac.strength(width=2, height=5)
    assert str(e.value) == cli_message("strength", "--width", "2", "--height", "5").replace("--width", "width")
    with pytest.raises(ValueError) as e:
        thermofrac.strength(size=70, backend="dense-lu")
    assert str(e.value) == cli_message("strength", "--size", "70", "--backend", "dense-lu").replace("for --backend", "for backend")
    with pytest.raises(ValueError) as e:
        thermofrac.lifetime(size=8, force=-1.0, kt=0.01)
    assert "-1 is not allowed" in str(e.value) and str(e.value).startswith("invalid value for force:")
    # Rules the command line applies while parsing: the same rule text.
    with pytest.raises(ValueError) as e:
        thermofrac.modulus(porosity=1.5)
    assert str(e.value).split(": ", 1)[1] in cli_message("modulus", "--porosity", "1.5")
    with pytest.raises(ValueError, match="is not a threshold law"):
        thermofrac.strength(size=8, thresholds="gamma:2")
    with pytest.raises(ValueError, match="geometry"):
        thermofrac.strength(geometry="hexagonal")
    with pytest.raises(ValueError, match="samples"):
        thermofrac.strength(samples=0)
    with pytest.raises(ValueError, match="porosity"):
        thermofrac.strength(porosity="lots")
    with pytest.raises(ValueError, match="depth goes with width and height"):
        thermofrac.strength(geometry="cubic", size=6, depth=4)


def test_a_trace_has_the_command_lines_rows_and_a_network_run_the_same(tmp_path):
    flags = ["--size", "16", "--porosity", "0.1", "--samples", "3", "--seed", "4", "--force", "0.25", "--kt", "0.02"]
    path = tmp_path / "trace.csv"
    cli("lifetime", *flags, "--trace", str(path), "--threads", "2")
    result = thermofrac.lifetime(size=16, porosity=0.1, samples=3, seed=4, force=0.25, kt=0.02, trace=True, threads=2)
    written = thermofrac._read_trace(str(path))
    assert list(result.trace.columns) == list(written.columns)
    assert result.trace.equals(written)
    assert sorted(set(result.trace["sample"])) == [0, 1, 2]
    # One sample's network run by hand: the same rows, bit for bit.
    net = thermofrac.Network(size=16, porosity=0.1, seed=4, sample=1)
    run = net.lifetime(force=0.25, kt=0.02, trace=True)
    rows = result.trace[result.trace["sample"] == 1].drop(columns=["sample", "seed"]).reset_index(drop=True)
    assert run["trace"].equals(rows)
    assert run["trace"]["time"].iloc[-1] == result.lifetime[1]
    assert thermofrac.lifetime(size=16, force=0.25, kt=0.02).trace is None


def test_a_network_run_gives_its_film_as_frames():
    net = thermofrac.Network(size=16, porosity=0.1, seed=4)
    run = net.lifetime(force=0.25, kt=0.02, frames=4)
    frames = run["frames"]
    assert frames.dtype == np.uint8 and frames.ndim == 4 and frames.shape[0] == 4 and frames.shape[3] == 3
    # The springs turn blue as they break: the last frame differs from the first.
    assert not np.array_equal(frames[0], frames[-1])
    for bad in (-1, 1.5, True):
        with pytest.raises(ValueError, match="frames"):
            thermofrac.Network(size=8).lifetime(force=0.25, kt=0.02, frames=bad)
    with pytest.raises(ValueError, match="square lattice only"):
        thermofrac.Network(geometry="cubic", size=4).lifetime(force=0.25, kt=0.02, frames=2)
    with pytest.raises(ValueError, match="trace"):
        thermofrac.lifetime(size=8, force=0.25, kt=0.02, trace="yes")


def test_a_network_is_the_command_lines_sample():
    net = thermofrac.Network(size=16, porosity=0.1, seed=3)
    reference = thermofrac.strength(size=16, porosity=0.1, seed=3)
    assert net.seed == int(reference.seed[0])
    assert net.modulus() == reference.modulus[0]
    assert net.critical_force()["critical_force"] == reference.critical_force[0]
    assert not net.spanning
    again = thermofrac.Network(sample_seed=net.seed, size=16, porosity=0.1)
    thermal = thermofrac.lifetime(sample_seed=net.seed, size=16, porosity=0.1, force=0.15, kt=0.02)
    run = again.lifetime(force=0.15, kt=0.02)
    assert run["lifetime"] == thermal.lifetime[0]
    assert run["thermal_breaks"] == thermal.thermal_breaks[0]
    assert run["cascades"].shape[1] == 2


def test_the_intact_network_carries_the_load_exactly():
    net = thermofrac.Network(size=12)
    forces = net.forces
    bottom = net.springs[:, 0] == -1
    # Each of the 12 columns carries a per-column force of 1 through every row.
    assert abs(forces[bottom].sum() - 12.0) < 1e-9
    assert np.allclose(forces[net.vertical], 1.0, atol=1e-12)
    assert np.allclose(forces[~net.vertical], 0.0, atol=1e-12)
    assert abs(net.modulus() - 1.0) < 1e-12
    assert net.positions.shape == (144, 3) and net.displacement.shape == (144,)
    assert net.segments("all").shape == (net.spring_count, 2, 2)


def test_breaking_by_hand_and_quasi_static_steps():
    net = thermofrac.Network(size=10, porosity=0.05, seed=1)
    spring, load = net.next_break()
    assert net.step() == (spring, load)
    assert not net.intact[spring]
    with pytest.raises(ValueError, match="already broken"):
        net.break_springs([spring])
    with pytest.raises(ValueError, match="not a spring"):
        net.break_springs([10**6])
    intact = int(net.intact.sum())
    net.break_springs(np.flatnonzero(net.intact)[:3])
    assert int(net.intact.sum()) == intact - 3
    broken = net.segments("broken")
    assert len(broken) == 4 and len(net.segments("absent")) == int((~net.present).sum())


def test_a_plan_runs_into_a_store_that_loads_as_the_export(tmp_path):
    plan = thermofrac.Plan({"observable": "strength", "samples": 4, "seed": 1, "grid": {"size": [8, 10], "porosity": [0.0, 0.1]}}, name="tiny")
    assert plan.spec["samples"] == 4
    db = tmp_path / "tiny.sqlite"
    seen = []
    outcome = thermofrac.run(plan, db, threads=2, progress=lambda label, done, total: seen.append((done, total)))
    assert outcome == {"planned": 16, "already": 0, "written": 16, "stored": 16}
    assert seen and seen[-1][0] == seen[-1][1]
    assert thermofrac.run(plan, db, progress=False)["written"] == 0
    samples = thermofrac.load(db)
    export = json.loads(cli("sweep", "export", str(db), "--format", "json").stdout)
    assert list(samples.columns) == list(export["samples"][0].keys())
    assert samples["critical_force"].tolist() == [s["critical_force"] for s in export["samples"]]
    points = thermofrac.load(db, points=True)
    assert len(points) == 4 and "critical_force_mean" in points.columns
    path = tmp_path / "tiny.toml"
    path.write_text(plan.text)
    assert thermofrac.Plan.from_toml(path).spec == plan.spec


def test_bad_plans_and_stores_are_refused(tmp_path):
    with pytest.raises(ValueError, match="observable"):
        thermofrac.Plan({"observable": "speed", "grid": {"size": [8], "porosity": [0.1]}})
    with pytest.raises(ValueError, match="no such sweep database"):
        thermofrac.load(tmp_path / "missing.sqlite")
    garbage = tmp_path / "garbage.sqlite"
    garbage.write_bytes(b"this is not a database" * 100)
    with pytest.raises((thermofrac.SolverError, ValueError)):
        thermofrac.load(garbage)


@pytest.fixture
def ctrl_c():
    """Ctrl-C after a delay: Python's own SIGINT handler (a run started in the
    background inherits SIGINT ignored, and then `interrupt_main` does nothing)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timers = []

    def after(seconds):
        timer = threading.Timer(seconds, _thread.interrupt_main)
        timer.start()
        timers.append(timer)

    yield after
    for timer in timers:
        timer.join()
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_stops_a_long_batch_soon(ctrl_c):
    # 400 samples at L = 40 take about a minute on two cores; Ctrl-C after 0.5 s must
    # end the call within the samples in flight.
    started = time.monotonic()
    ctrl_c(0.5)
    with pytest.raises(KeyboardInterrupt):
        thermofrac.lifetime(size=40, porosity=0.1, samples=400, force=0.2, kt=0.01, threads=2)
    assert time.monotonic() - started < 15


def test_an_interrupted_sweep_keeps_what_it_stored_and_resumes(tmp_path, ctrl_c):
    plan = thermofrac.Plan({"observable": "strength", "samples": 4000, "seed": 5, "grid": {"size": [32], "porosity": [0.1]}}, name="long")
    db = tmp_path / "long.sqlite"
    ctrl_c(1.0)
    with pytest.raises(KeyboardInterrupt):
        thermofrac.run(plan, db, threads=2, progress=False)
    kept = len(thermofrac.load(db))
    assert 0 < kept < 4000
    small = thermofrac.Plan({"observable": "strength", "samples": 4000, "seed": 5, "grid": {"size": [32], "porosity": [0.1]}}, name="long")
    outcome = thermofrac.run(small, db, threads=2, progress=False)
    assert outcome["already"] == kept and outcome["stored"] == 4000


def test_backends_are_listed():
    names = list(thermofrac.backends())
    assert names[0] == "auto" and "cholesky" in names and "dense-lu" in names


@pytest.mark.filterwarnings("ignore:a stepped sample that lasts to its cap")
def test_the_keywords_are_declared_once_with_the_engines_defaults():
    import inspect

    for function in (thermofrac.modulus, thermofrac.strength, thermofrac.lifetime, thermofrac.Network):
        p = inspect.signature(function).parameters
        # The engine's ScenarioSpec::DEFAULT: the paper's 50 × 50 periodic square lattice.
        assert (p["size"].default, p["geometry"].default, p["lateral"].default) == (50, "square", "periodic")
        assert p["porosity"].default == 0.0 and p["thresholds"].default == "homogeneous"
        assert p["backend"].default == "auto"
    life = inspect.signature(thermofrac.lifetime).parameters
    assert life["force"].default is inspect.Parameter.empty
    assert (life["dynamics"].default, life["criterion"].default) == ("event", "two-sided")
    assert life["noise_variance"].default == "kt"
    assert inspect.signature(thermofrac.Network.lifetime).parameters["max_steps"].default is None
    with pytest.raises(TypeError, match="porosty"):
        thermofrac.strength(porosty=0.1)
    with pytest.raises(TypeError, match="force"):
        thermofrac.lifetime(kt=0.01)
    with pytest.raises(TypeError):
        thermofrac.modulus(8)


def test_ctrl_c_stops_a_long_thermal_sample_within_a_second(ctrl_c):
    # One stepped sample whose springs break about e⁻⁶⁶ per step, under a cap of 10¹⁴
    # steps (days of stepping): the dynamics polls the interrupt between steps, so
    # Ctrl-C ends it at once, in a batch and on a network by hand.
    for run in (
        lambda: thermofrac.lifetime(size=8, force=0.2, kt=0.005, samples=1, dynamics="stepped", max_steps=10**14),
        lambda: thermofrac.Network(size=8, seed=1).lifetime(force=0.2, kt=0.005, dynamics="stepped", max_steps=10**14),
    ):
        started = time.monotonic()
        ctrl_c(0.3)
        with pytest.raises(KeyboardInterrupt):
            run()
        assert time.monotonic() - started < 1.5


def test_a_bundle_refuses_interior_pore_sites():
    with pytest.raises(ValueError, match="pore_sites.*bundle"):
        thermofrac.strength(geometry="bundle", size=50, porosity=0.5, pore_sites="interior")


def test_a_stepped_cap_out_of_reach_is_warned_of():
    # k_BT = 1e-30: nothing can break before the cap, so the sample ends at once,
    # censored; the cap itself would take centuries to step through, and says so.
    with pytest.warns(UserWarning, match="years"):
        out = thermofrac.lifetime(size=8, force=0.3, kt=1e-30, samples=1, dynamics="stepped", max_steps=2**63)
    assert out.censored_after[0] == 2.0**63


def test_what_would_not_fit_in_memory_raises_before_anything_is_built(tmp_path):
    # These used to build the lattice (or hold every result) and kill the interpreter.
    for kwargs in ({"size": 8192}, {"geometry": "cubic", "size": 400}):
        with pytest.raises(ValueError, match=r"invalid value for size: the size would need about .* GiB"):
            thermofrac.Network(**kwargs)
    with pytest.raises(ValueError, match=r"invalid value for samples: the samples would need about .* GiB"):
        thermofrac.modulus(size=3, samples=10**7)
    plan = thermofrac.Plan({"observable": "strength", "samples": 2, "seed": 1, "grid": {"size": [8192], "porosity": [0.0]}})
    with pytest.raises(ValueError, match=r"grid.size: the size would need about .* GiB"):
        thermofrac.run(plan, tmp_path / "never-made.sqlite", progress=False)
    assert not (tmp_path / "never-made.sqlite").exists()


def test_every_argument_error_names_its_argument(tmp_path):
    net = thermofrac.Network(size=8)
    for springs, says in (
        ([-1], "springs[0]: -1 is not allowed: it must be ≥ 0"),
        ([2**64], "springs[0]: 18446744073709551616 is too large"),
        ([1.7], "springs[0]: 1.7 is not a non-negative whole number"),
        ([True], "springs[0]: True is not a non-negative whole number"),
        ([3, np.float64(2.0)], "springs[1]"),
        (5, "springs: 5 is not a sequence"),
    ):
        with pytest.raises(ValueError) as e:
            net.break_springs(springs)
        assert "invalid value for " + says in str(e.value), str(e.value)
    assert net.intact.all(), "a refused call breaks nothing"
    net.break_springs(np.array([1, 2], dtype=np.int64))
    assert not net.intact[1] and not net.intact[2]
    for kwargs, says in (
        ({"seed": -1}, "seed: -1 is not allowed"),
        ({"seed": 2**64}, "seed: 18446744073709551616 is too large"),
        ({"samples": 2.5}, "samples: 2.5 is not"),
        ({"threads": -2}, "threads: -2 is not allowed"),
    ):
        with pytest.raises(ValueError, match=re.escape(says)):
            thermofrac.modulus(size=4, **kwargs)
    plan = thermofrac.Plan({"observable": "strength", "samples": 1, "seed": 1, "grid": {"size": [4], "porosity": [0.0]}})
    for threads, says in ((-1, "threads: -1 is not allowed"), (2**64, "threads: 18446744073709551616 is too large"), (1.5, "threads: 1.5 is not")):
        with pytest.raises(ValueError, match=re.escape(says)):
            thermofrac.run(plan, tmp_path / "t.sqlite", threads=threads, progress=False)
    for spec, error, says in (
        ({b"observable": "strength"}, TypeError, "spec: b'observable' is not a string"),
        ({"grid": {1: [8]}}, TypeError, "spec['grid']: 1 is not a string"),
        ({"grid": {"size": [object]}}, TypeError, "spec['grid']['size'][0]"),
        ([("observable", "strength")], TypeError, "invalid value for spec"),
    ):
        with pytest.raises(error, match=re.escape(says)):
            thermofrac.Plan(spec)
    with pytest.raises(TypeError, match="invalid value for plan"):
        thermofrac.run({"observable": "strength"}, tmp_path / "t.sqlite")
    with pytest.raises(TypeError, match="invalid value for db"):
        thermofrac.load(3)
    with pytest.raises(ValueError, match="which is one of"):
        net.segments(["intact"])


def test_docstring_examples_run():
    import doctest

    failed, attempted = doctest.testmod(thermofrac, optionflags=doctest.ELLIPSIS)
    assert attempted > 0
    assert failed == 0


def test_progress_line_prints_each_count_once(capsys):
    bar = thermofrac._Bar()
    bar._tqdm = None
    for done in (0, 1, 2, 2):
        bar("points", done, 2)
    bar.close()
    err = capsys.readouterr().err
    assert err == "\rpoints: 0/2\rpoints: 1/2\rpoints: 2/2\n"
