"""Tests of the Python module: `pip install ./python` then `pytest python/tests`.

The command line they compare with is `AERATE_CLI` (else target/release/aerate
or target/debug/aerate under the repository). The full-sequence test reads
../shared/data/sph-a when it is there and says so when it is not.
"""

import filecmp
import os
import pathlib
import subprocess

import numpy as np
import pytest

import aerate

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "fixtures" / "sph-a"
SHARED = ROOT.parent / "shared" / "data" / "sph-a"


def cli():
    env = os.environ.get("AERATE_CLI")
    if env:
        return env
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "aerate"
        if p.exists():
            return str(p)
    pytest.fail("no aerate command line: build it (cargo build -p aerate) or set AERATE_CLI")


def pool(n_side=12, spacing=0.02, seed=1):
    """A cube of jittered particles at rest (no bubbles come of it: it traps no air)."""
    rng = np.random.default_rng(seed)
    g = np.stack(
        np.meshgrid(*(np.arange(n_side) for _ in range(3)), indexing="ij"), -1
    ).reshape(-1, 3)
    x = (g + 0.5 + rng.uniform(-0.1, 0.1, g.shape)) * spacing
    return x.astype(np.float32), np.zeros_like(x, dtype=np.float32)


def frames(pattern: pathlib.Path):
    return sorted(pattern.parent.glob(pattern.name.replace("{}", "*")), key=lambda p: int(p.stem.split("_")[-1]))


# --- parameters -------------------------------------------------------------


def test_parameters_take_the_toml_names_and_refuse_bad_values_by_name():
    sim = aerate.BubbleSim(0.04, merge=True, radius_max=0.03, up="y", grid_origin=(0, 0, 0))
    assert "cell_size=0.08" in repr(sim)
    with pytest.raises(ValueError, match="unknown parameter `radius_mx` \\(did you mean `radius_max`\\?\\)"):
        aerate.BubbleSim(0.04, radius_mx=0.03)
    with pytest.raises(ValueError, match="`merge` takes True or False"):
        aerate.BubbleSim(0.04, merge=1)
    with pytest.raises(ValueError, match="`cell_size` takes a number"):
        aerate.BubbleSim(0.04, cell_size="big")
    with pytest.raises(ValueError, match="`up` takes one of y, z"):
        aerate.BubbleSim(0.04, up="x")
    with pytest.raises(ValueError, match="radius_min"):
        aerate.BubbleSim(0.04, radius_min=-1.0)
    with pytest.raises(ValueError, match="spacing"):
        aerate.BubbleSim(-0.04)
    with pytest.raises(ValueError, match="bounds"):
        aerate.BubbleSim(0.04, bounds=(0, 0, 0))
    assert set(aerate.PARAMETERS) >= {"cell_size", "radius_min", "merge", "seed", "emission"}
    assert aerate.PARAMETERS["emission"] == ("choice", ["trapped", "paper"])


# --- live mode --------------------------------------------------------------


def test_step_reads_float32_arrays_and_converts_others_the_same():
    frames = [aerate.read(f) for f in sorted(FIXTURE.glob("*.bgeo"))]
    keys = dict(cell_size=0.08, radius_min=0.01, radius_max=0.04, particle_radius=0.02, emission="paper")
    bounds = ((-2.0, 0.0, -0.75), (2.0, 3.0, 0.75))
    a = aerate.BubbleSim(bounds=bounds, **keys)
    b = aerate.BubbleSim(bounds=bounds, **keys)
    for w in frames:
        x, v = w["position"], w["velocity"]
        sa = a.step(x, v, 1 / 25)
        # float64, and a strided view of a wider array: converted first.
        wide = np.zeros((len(v), 6), dtype=np.float32)
        wide[:, ::2] = v
        sb = b.step(x.astype(np.float64), wide[:, ::2], 1 / 25)
        assert sa == sb
    assert sa["water_particles"] == len(x)
    ba, bb = a.bubbles(), b.bubbles()
    assert len(a) > 0
    for k in ("position", "velocity", "radius", "id", "age", "type"):
        assert np.array_equal(ba[k], bb[k]), k
    assert ba["position"].dtype == np.float32 and ba["position"].shape == (len(a), 3)
    assert ba["id"].dtype == np.uint64 and ba["type"].dtype == np.uint8
    assert a.frame == 3


def test_a_plunging_jet_entrains_air_counted_in_cubic_metres():
    # A pool 12 particles deep with a jet 4 cm across falling into it at
    # 2.5 m/s: sub-grid entrainment at the spectrum's sizes, and the air's
    # tallies in the step's dict, as floats.
    spacing, side, depth = 0.005, 0.16, 0.06
    n = int(side / spacing)
    g = np.stack(np.meshgrid(np.arange(n), np.arange(int(depth / spacing)), np.arange(n), indexing="ij"), -1).reshape(-1, 3)
    pool_x = (g + 0.5) * spacing
    off = (pool_x[:, 0] - side / 2) ** 2 + (pool_x[:, 2] - side / 2) ** 2
    inside = off <= 0.02**2
    keep = ~inside | (pool_x[:, 1] < depth - 2 * spacing)
    jet = pool_x[inside][:, [0, 2]]
    levels = np.arange(depth - 2 * spacing + spacing / 2, depth + 0.2, spacing)
    # One column of falling particles over each point of the jet's footprint.
    cols = {(round(a, 6), round(b, 6)) for a, b in jet}
    jet_x = np.array([[a, y, b] for (a, b) in sorted(cols) for y in levels], dtype=np.float32)
    x = np.concatenate([pool_x[keep], jet_x]).astype(np.float32)
    v = np.zeros_like(x)
    v[len(pool_x[keep]):, 1] = -2.5
    sim = aerate.BubbleSim(
        spacing,
        bounds=((0, 0, 0), (side, 0.5, side)),
        entrainment="plunging",
        radius_distribution="spectrum",
        separate=False,
    )
    s = sim.step(x, v, 1 / 24)
    assert s["jets"] == 1
    assert s["entrained"] > 100
    assert isinstance(s["air_subgrid"], float) and s["air_subgrid"] > 0
    r = sim.bubbles()["radius"]
    assert len(r) == s["entrained"] and 1e-4 <= r.min() and r.max() <= 5e-3
    assert s["air_alive"] == pytest.approx(float(np.sum(4 / 3 * np.pi * r.astype(np.float64) ** 3)), rel=1e-9)


def test_step_refuses_bad_arrays_with_a_message():
    sim = aerate.BubbleSim(0.02)
    x, v = pool()
    with pytest.raises(ValueError, match=r"`positions` must be an \(N, 3\) array"):
        sim.step(x[:, :2], v, 0.04)
    with pytest.raises(ValueError, match="1727 velocities for 1728 positions"):
        sim.step(x, v[:-1], 0.04)
    with pytest.raises(ValueError, match="invalid time step -1 s"):
        sim.step(x, v, -1.0)
    with pytest.raises(ValueError):
        sim.step("not an array", v, 0.04)


def test_live_mode_writes_the_bubbles_of_aerate_run_bit_for_bit(tmp_path):
    # The engine's parameters all given, so the command line's plan derives
    # nothing: stepping the frames here must write the same bytes.
    files = frames(FIXTURE / "ParticleData_Fluid_{}.bgeo")
    assert len(files) == 3
    keys = dict(cell_size=0.08, radius_min=0.01, radius_max=0.04, particle_radius=0.02, seed=3)
    bounds = ((-2.0, 0.0, -0.75), (2.0, 3.0, 0.75))
    cli_out = tmp_path / "cli"
    subprocess.run(
        [cli(), "run", "-i", str(FIXTURE / "ParticleData_Fluid_{}.bgeo"), "-o", str(cli_out / "b_{}.bgeo"),
         "--fps", "25", "--bounds", "-2,0,-0.75,2,3,0.75", "--emission", "paper", "-q"]
        + [a for k, val in keys.items() for a in (f"--{k.replace('_', '-')}", str(val))],
        check=True,
    )
    sim = aerate.BubbleSim(bounds=bounds, emission="paper", **keys)
    (tmp_path / "py").mkdir()
    written = 0
    for f in files:
        w = aerate.read(f)
        sim.step(w["position"], w["velocity"], 1 / 25)
        name = f"b_{f.stem.split('_')[-1]}.bgeo"
        sim.write(tmp_path / "py" / name)
        assert filecmp.cmp(cli_out / name, tmp_path / "py" / name, shallow=False), name
        written += len(sim)
    assert written > 0, "the frames make bubbles"


def test_for_cache_takes_the_runs_defaults_so_live_mode_writes_its_bytes(tmp_path):
    # No key given: the spacing, cell, radii and bounds are the run's own.
    pattern = str(FIXTURE / "ParticleData_Fluid_{}.bgeo")
    aerate.run(input=pattern, output=str(tmp_path / "cli" / "b_####.bgeo"), fps=25)
    sim = aerate.BubbleSim.for_cache(input=pattern, fps=25)
    (tmp_path / "py").mkdir()
    born = 0
    for f in frames(FIXTURE / "ParticleData_Fluid_{}.bgeo"):
        w = aerate.read(f)
        born += sim.step(w["position"], w["velocity"], 1 / 25)["emitted"]
        name = f"b_{int(f.stem.split('_')[-1]):04d}.bgeo"
        sim.write(tmp_path / "py" / name)
        assert filecmp.cmp(tmp_path / "cli" / name, tmp_path / "py" / name, shallow=False), name
    assert born > 0
    with pytest.raises(ValueError, match="input"):
        aerate.BubbleSim.for_cache(fps=25)


def test_for_cache_on_a_gapped_cache_steps_by_the_frames_between(tmp_path):
    # Frames 39 and 41 only (every 2nd): dt is 2 / 25 at the second, as the
    # run takes it.
    import shutil

    src = tmp_path / "src"
    src.mkdir()
    for f in (39, 41):
        shutil.copy(FIXTURE / f"ParticleData_Fluid_{f}.bgeo", src / f"w_{f}.bgeo")
    pattern = str(src / "w_{}.bgeo")
    aerate.run(input=pattern, output=str(tmp_path / "cli" / "b_####.bgeo"), fps=25)
    sim = aerate.BubbleSim.for_cache(input=pattern, fps=25)
    (tmp_path / "py").mkdir()
    last = None
    for f in (39, 41):
        w = aerate.read(src / f"w_{f}.bgeo")
        sim.step(w["position"], w["velocity"], (f - last if last else 1) / 25)
        last = f
        name = f"b_{f:04d}.bgeo"
        sim.write(tmp_path / "py" / name)
        assert filecmp.cmp(tmp_path / "cli" / name, tmp_path / "py" / name, shallow=False), name


# --- files ------------------------------------------------------------------


@pytest.mark.parametrize("ext", ["bgeo", "bgeo.gz", "vtk", "ply", "pdc", "bin", "csv", "xyz", "usda"])
def test_write_then_read_gives_the_points_back(tmp_path, ext):
    x, v = pool(6)
    ids = np.arange(len(x), dtype=np.int64)
    path = tmp_path / f"p.{ext}"
    aerate.write(path, {"position": x, "velocity": v + 1.5, "id": ids})
    back = aerate.read(path)
    assert np.allclose(back["position"], x, atol=1e-6)
    if ext != "xyz":
        # Canonical names whatever the format: PLY and CSV store a vector as
        # three columns, joined back into `velocity`; ids are uint64.
        assert np.allclose(back["velocity"], v + 1.5, atol=1e-6)
        assert back["id"].dtype == np.uint64 and (back["id"] == ids).all()
        # raw=True: the file's own names.
        raw = aerate.read(path, raw=True)
        if ext in ("ply", "csv"):
            assert np.allclose(np.stack([raw["vx"], raw["vy"], raw["vz"]], axis=1), v + 1.5, atol=1e-6)
            assert "velocity" not in raw
        else:
            assert "velocity" in raw


def test_read_names_the_file_and_the_place_of_bad_bytes(tmp_path):
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nend_header\n")
    with pytest.raises(OSError, match="bad.ply"):
        aerate.read(bad)
    with pytest.raises(OSError, match="missing.bgeo"):
        aerate.read(tmp_path / "missing.bgeo")
    with pytest.raises(ValueError, match="extension"):
        aerate.write(tmp_path / "p.unknown", {"position": np.zeros((1, 3))})
    with pytest.raises(ValueError, match="position"):
        aerate.write(tmp_path / "p.ply", {"v": np.zeros((1, 3))})


def test_read_gives_every_attribute_of_a_bgeo():
    w = aerate.read(FIXTURE / "ParticleData_Fluid_40.bgeo")
    assert w["position"].shape[1] == 3 and w["position"].dtype == np.float32
    assert w["velocity"].shape == w["position"].shape and w["id"].dtype == np.uint64
    assert len(w["position"]) > 10_000
    assert aerate.read(FIXTURE / "ParticleData_Fluid_40.bgeo", raw=True)["id"].dtype == np.int64


@pytest.mark.parametrize("ext", ["bgeo", "vtk", "ply", "pdc", "bin", "csv", "usda"])
def test_a_written_bubble_file_reads_back_under_the_names_of_bubbles(tmp_path, ext):
    # What the run writes (BGEO v/pscale, PDC velocity/radiusPP/particleId,
    # PLY vx vy vz...) comes back as sim.bubbles() gives it: same names,
    # same dtypes.
    pattern = FIXTURE / "ParticleData_Fluid_{}.bgeo"
    sim = aerate.BubbleSim.for_cache(input=str(pattern), fps=25)
    for f in frames(pattern):
        w = aerate.read(f)
        sim.step(w["position"], w["velocity"], 1 / 25)
    live = sim.bubbles()
    assert len(live["id"]) > 0
    path = tmp_path / f"b.{ext}"
    sim.write(path)
    back = aerate.read(path)
    # RealFlow's layout has no radius or type channel (the radius goes in
    # uvw's first component, which a foreign file uses otherwise).
    names = ("position", "velocity", "id", "age") if ext == "bin" else ("position", "velocity", "radius", "id", "age", "type")
    for name in names:
        assert name in back, (ext, name, sorted(back))
        assert back[name].dtype == live[name].dtype, (ext, name)
        assert back[name].shape == live[name].shape, (ext, name)
    order = np.argsort(back["id"])
    assert (back["id"][order] == np.sort(live["id"])).all()


# --- aerate run ---------------------------------------------------------------


def run_both(tmp_path, pattern, extra):
    ticks = []
    totals = aerate.run(input=str(pattern), output=str(tmp_path / "py" / "b_####.bgeo"), progress=ticks.append, **extra)
    args = [cli(), "run", "-i", str(pattern), "-o", str(tmp_path / "cli" / "b_####.bgeo"), "-q"]
    for k, v in extra.items():
        args += [f"--{k.replace('_', '-')}", str(v)]
    subprocess.run(args, check=True)
    # The frames (the checkpoint beside them names its own output paths).
    py = sorted(p.name for p in (tmp_path / "py").glob("b_*"))
    assert py == sorted(p.name for p in (tmp_path / "cli").glob("b_*"))
    for name in py:
        assert filecmp.cmp(tmp_path / "py" / name, tmp_path / "cli" / name, shallow=False), name
    return totals, ticks, py


def test_run_writes_the_bytes_of_the_command_line(tmp_path):
    totals, ticks, names = run_both(tmp_path, FIXTURE / "ParticleData_Fluid_{}.bgeo", {"fps": 25})
    assert [t["frame"] for t in ticks] == [39, 40, 41]
    assert [t["done"] for t in ticks] == [1, 2, 3] and ticks[-1]["total"] == 3
    assert totals["frames"] == 3 and totals["alive"] == ticks[-1]["alive"]
    assert names == ["b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo"]


def test_run_on_the_whole_shared_sequence_writes_the_bytes_of_the_command_line(tmp_path):
    if not SHARED.exists():
        pytest.skip(f"{SHARED} is absent: the full-sequence comparison is skipped")
    totals, ticks, names = run_both(tmp_path, SHARED / "ParticleData_Fluid_{}.bgeo", {"fps": 25, "threads": 2})
    assert len(names) == 84 and totals["emitted"] > 1000


def test_a_progress_callback_stops_the_run_and_resume_continues(tmp_path):
    out = tmp_path / "b_####.bgeo"
    pattern = str(FIXTURE / "ParticleData_Fluid_{}.bgeo")

    def stop_after_first(t):
        return t["done"] < 1

    with pytest.raises(RuntimeError, match="stopped|interrupted|resume"):
        aerate.run(input=pattern, output=str(out), fps=25, progress=stop_after_first)
    assert sorted(p.name for p in tmp_path.glob("b_*.bgeo")) == ["b_0039.bgeo"]

    class Boom(Exception):
        pass

    def boom(t):
        raise Boom("from the callback")

    with pytest.raises(Boom):
        aerate.run(input=pattern, output=str(out), fps=25, resume=True, progress=boom)
    # The callback runs after its frame went to the writer: 40 is written.
    assert sorted(p.name for p in tmp_path.glob("b_*.bgeo")) == ["b_0039.bgeo", "b_0040.bgeo"]
    totals = aerate.run(input=pattern, output=str(out), fps=25, resume=True)
    assert sorted(p.name for p in tmp_path.glob("b_*.bgeo")) == ["b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo"]
    assert totals["frames"] == 1, "frames of this call"
    # The same bytes as one uninterrupted run.
    whole = tmp_path / "whole"
    aerate.run(input=pattern, output=str(whole / "b_####.bgeo"), fps=25)
    for name in ("b_0039.bgeo", "b_0040.bgeo", "b_0041.bgeo"):
        assert filecmp.cmp(tmp_path / name, whole / name, shallow=False), name


def test_ctrl_c_during_a_run_raises_keyboard_interrupt_with_the_frames_written(tmp_path):
    import signal

    def interrupt(t):
        if t["frame"] == 40:
            signal.raise_signal(signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        aerate.run(input=str(FIXTURE / "ParticleData_Fluid_{}.bgeo"), output=str(tmp_path / "b_####.bgeo"), fps=25, progress=interrupt)
    assert sorted(p.name for p in tmp_path.glob("b_*.bgeo")) == ["b_0039.bgeo", "b_0040.bgeo"]


def test_run_refuses_unknown_settings_and_names_missing_input(tmp_path):
    with pytest.raises(ValueError, match="fsp"):
        aerate.run(input="x_{}.bgeo", output=str(tmp_path / "b_{}.bgeo"), fsp=25)
    with pytest.raises((ValueError, OSError), match="nothing_here"):
        aerate.run(input=str(tmp_path / "nothing_here_{}.bgeo"), output=str(tmp_path / "b_{}.bgeo"))


def test_checkpoint_and_output_folder_failures_raise_oserror(tmp_path):
    pattern = str(FIXTURE / "ParticleData_Fluid_{}.bgeo")
    # --resume with no checkpoint beside the outputs.
    with pytest.raises(OSError, match="checkpoint"):
        aerate.run(input=pattern, output=str(tmp_path / "none" / "b_####.bgeo"), fps=25, resume=True)
    # A damaged checkpoint.
    out = tmp_path / "b_####.bgeo"
    aerate.run(input=pattern, output=str(out), fps=25)
    (checkpoint,) = tmp_path.glob(".*.aerate-resume")
    data = bytearray(checkpoint.read_bytes())
    data[len(data) // 2] ^= 0x40
    checkpoint.write_bytes(bytes(data))
    with pytest.raises(OSError, match="damaged"):
        aerate.run(input=pattern, output=str(out), fps=25, resume=True)
    # An output folder under a file.
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    with pytest.raises(OSError):
        aerate.run(input=pattern, output=str(blocker / "b_####.bgeo"), fps=25)


def test_the_houdini_recipe_data_flow_without_houdini():
    # docs/houdini.md reads P and v as bytes (read-only numpy views) and writes
    # the bubbles back as bytes: the same calls, without hou.
    frames = [aerate.read(f) for f in sorted(FIXTURE.glob("*.bgeo"))]
    keys = dict(cell_size=0.08, radius_min=0.01, radius_max=0.04, particle_radius=0.02, seed=3, emission="paper")
    sim = aerate.BubbleSim(bounds=((-2.0, 0.0, -0.75), (2.0, 3.0, 0.75)), **keys)
    ref = aerate.BubbleSim(bounds=((-2.0, 0.0, -0.75), (2.0, 3.0, 0.75)), **keys)
    for w in frames:
        P = np.frombuffer(w["position"].tobytes(), dtype=np.float32).reshape(-1, 3)
        V = np.frombuffer(w["velocity"].tobytes(), dtype=np.float32).reshape(-1, 3)
        assert not P.flags.writeable
        assert sim.step(P, V, 1 / 25) == ref.step(w["position"], w["velocity"], 1 / 25)
    b = sim.bubbles()
    n = len(sim)
    assert n > 0
    assert len(b["position"].tolist()) == n
    assert len(b["velocity"].tobytes()) == 12 * n and len(b["radius"].tobytes()) == 4 * n
    assert len(b["id"].astype(np.int32).tobytes()) == 4 * n


def test_slips_are_warned_through_warnings_and_named():
    # A frame rate given as dt, and no spacing: AerateWarning, a UserWarning
    # that warnings filters and catch_warnings see.
    import warnings

    assert issubclass(aerate.AerateWarning, UserWarning)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim = aerate.BubbleSim()
        aerate.BubbleSim(cell_size=0.05)
    assert [w.category for w in caught] == [aerate.AerateWarning]
    assert "no spacing" in str(caught[0].message)
    pos = np.zeros((8, 3), dtype=np.float32)
    with pytest.warns(aerate.AerateWarning, match="over a second"):
        sim.step(pos, pos, 24)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim.step(pos, pos, 1 / 24)
    # None for velocities, and inverted bounds, say what is wrong.
    with pytest.raises(ValueError, match="velocities` is None"):
        sim.step(pos, None, 1 / 24)
    with pytest.raises(ValueError, match="first corner must be the low one"):
        aerate.BubbleSim(0.02, bounds=((1, 1, 1), (0, 0, 0)))


def test_a_runs_warnings_come_through_warnings_in_python_names_not_on_stderr(tmp_path, capfd):
    # A cell under the fixture's spacing, and a budget of 5 bubbles.
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        totals = aerate.run(
            input=str(FIXTURE / "ParticleData_Fluid_{}.bgeo"),
            output=str(tmp_path / "b_####.bgeo"),
            fps=25,
            cell_size=0.02,
            max_bubbles=5,
        )
    said = [str(w.message) for w in caught if w.category is aerate.AerateWarning]
    assert said == totals["warnings"] and len(said) >= 2, said
    cell = next(w for w in said if "is under the particle spacing" in w)
    assert cell.startswith("warning: cell_size=0.02 is under") and "--" not in cell, cell
    cap = next(w for w in said if "max_bubbles=5 was reached" in w)
    assert "hint: raise max_bubbles=" in cap, cap
    assert "warning" not in capfd.readouterr().err


def test_a_run_stopped_by_its_callback_is_interrupted_and_a_bad_callback_fails_first(tmp_path):
    pattern = str(FIXTURE / "ParticleData_Fluid_{}.bgeo")
    out = tmp_path / "b_####.bgeo"
    assert issubclass(aerate.Interrupted, RuntimeError)
    with pytest.raises(aerate.Interrupted, match="interrupted; every frame up to 39"):
        aerate.run(input=pattern, output=str(out), fps=25, progress=lambda t: False)
    # Not callable: refused before any frame is written.
    fresh = tmp_path / "fresh"
    with pytest.raises(TypeError, match="progress must be callable"):
        aerate.run(input=pattern, output=str(fresh / "b_####.bgeo"), fps=25, progress=5)
    assert not fresh.exists()
