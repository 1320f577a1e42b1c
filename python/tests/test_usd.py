"""aerate's OpenUSD output, opened with Pixar's own library (`pip install usd-core`).

Each frame's `.usda` holds the bubbles of the same run written as BGEO: the
points, widths (twice pscale), velocities and ids, and a stage that says the
run's up axis, metres a unit and frame rate. CI installs usd-core; without it
these tests are skipped and say so.
"""

import subprocess

import numpy as np
import pytest

import aerate

from test_aerate import FIXTURE, cli

pxr = pytest.importorskip("pxr", reason="Pixar's usd-core is not installed: pip install usd-core")
from pxr import Usd, UsdGeom  # noqa: E402


def run(out, *extra):
    args = [cli(), "run", "-q", "-i", str(FIXTURE / "ParticleData_Fluid_{}.bgeo"), "-o", str(out), *extra]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize(
    "extra, up, mpu, fps",
    [
        (["--fps", "25"], "Y", 1.0, 25.0),
        (["--fps", "23.976", "--up", "z", "--scale", "0.5"], "Z", 0.5, 23.976),
    ],
)
def test_usd_frames_hold_the_bubbles_of_the_bgeo_run_and_say_the_stage(tmp_path, extra, up, mpu, fps):
    run(tmp_path / "bgeo" / "b_####.bgeo", *extra)
    run(tmp_path / "usd" / "b_####.usda", *extra)
    names = sorted(p.stem for p in (tmp_path / "bgeo").glob("*.bgeo"))
    assert names == sorted(p.stem for p in (tmp_path / "usd").glob("*.usda")) and names
    seen = 0
    for name in names:
        frame = int(name.split("_")[-1])
        b = aerate.read(str(tmp_path / "bgeo" / f"{name}.bgeo"))
        stage = Usd.Stage.Open(str(tmp_path / "usd" / f"{name}.usda"))
        assert UsdGeom.GetStageUpAxis(stage) == up
        assert UsdGeom.GetStageMetersPerUnit(stage) == mpu
        assert stage.GetTimeCodesPerSecond() == fps
        assert stage.GetStartTimeCode() == frame and stage.GetEndTimeCode() == frame
        prim = stage.GetDefaultPrim()
        assert prim.GetPath() == "/bubbles" and prim.IsA(UsdGeom.Points)
        points = UsdGeom.Points(prim)
        p = np.array(points.GetPointsAttr().Get() or [], dtype=np.float32).reshape(-1, 3)
        v = np.array(points.GetVelocitiesAttr().Get() or [], dtype=np.float32).reshape(-1, 3)
        w = np.array(points.GetWidthsAttr().Get() or [], dtype=np.float32)
        ids = np.array(points.GetIdsAttr().Get() or [], dtype=np.int64)
        np.testing.assert_array_equal(p, b["position"])
        np.testing.assert_array_equal(v, b["velocity"])
        np.testing.assert_array_equal(w, 2 * b["radius"])
        np.testing.assert_array_equal(ids, b["id"])
        pv = UsdGeom.PrimvarsAPI(prim)
        age = np.array(pv.GetPrimvar("age").Get() or [], dtype=np.float32)
        kind = np.array(pv.GetPrimvar("type").Get() or [], dtype=np.int64)
        assert pv.GetPrimvar("age").GetInterpolation() == "vertex"
        np.testing.assert_array_equal(age, b["age"])
        np.testing.assert_array_equal(kind, b["type"])
        if len(p):
            # The written extent is the schema's own, computed by USD.
            ours = np.array(points.GetExtentAttr().Get(), dtype=np.float32)
            usd = np.array(UsdGeom.Boundable.ComputeExtentFromPlugins(points, Usd.TimeCode.Default()))
            np.testing.assert_allclose(ours, usd, rtol=0, atol=1e-6)
        seen += len(p)
    assert seen > 0, "the fixture's run made no bubbles to compare"


def test_one_usd_file_holds_every_frame_as_time_samples_equal_to_the_bgeo_run(tmp_path):
    run(tmp_path / "bgeo" / "b_####.bgeo", "--fps", "25")
    run(tmp_path / "bubbles.usda", "--fps", "25")
    stage = Usd.Stage.Open(str(tmp_path / "bubbles.usda"))
    names = sorted((tmp_path / "bgeo").glob("*.bgeo"))
    frames = [int(p.stem.split("_")[-1]) for p in names]
    assert stage.GetStartTimeCode() == frames[0] and stage.GetEndTimeCode() == frames[-1]
    assert stage.GetTimeCodesPerSecond() == 25.0 and UsdGeom.GetStageUpAxis(stage) == "Y"
    points = UsdGeom.Points(stage.GetDefaultPrim())
    assert points.GetPointsAttr().GetTimeSamples() == [float(f) for f in frames]
    assert points.GetWidthsInterpolation() == "vertex"
    age = UsdGeom.PrimvarsAPI(points.GetPrim()).GetPrimvar("age")
    for frame, path in zip(frames, names):
        b = aerate.read(str(path))
        p = np.array(points.GetPointsAttr().Get(frame) or [], dtype=np.float32).reshape(-1, 3)
        np.testing.assert_array_equal(p, b["position"])
        np.testing.assert_array_equal(
            np.array(points.GetVelocitiesAttr().Get(frame) or [], dtype=np.float32).reshape(-1, 3), b["velocity"]
        )
        np.testing.assert_array_equal(np.array(points.GetWidthsAttr().Get(frame) or [], dtype=np.float32), 2 * b["radius"])
        np.testing.assert_array_equal(np.array(points.GetIdsAttr().Get(frame) or [], dtype=np.int64), b["id"])
        np.testing.assert_array_equal(np.array(age.Get(frame) or [], dtype=np.float32), b["age"])


def test_live_mode_writes_a_usd_stage_of_its_bubbles_at_its_step(tmp_path):
    pattern = str(FIXTURE / "ParticleData_Fluid_{}.bgeo")
    sim = aerate.BubbleSim.for_cache(input=pattern, fps=25)
    for f in sorted(FIXTURE.glob("ParticleData_Fluid_*.bgeo")):
        w = aerate.read(f)
        sim.step(w["position"], w["velocity"], 1 / 25)
    sim.write(tmp_path / "live.usda", fps=25)
    stage = Usd.Stage.Open(str(tmp_path / "live.usda"))
    assert UsdGeom.GetStageUpAxis(stage) == "Y" and stage.GetTimeCodesPerSecond() == 25.0
    assert stage.GetStartTimeCode() == sim.frame
    b = sim.bubbles()
    points = UsdGeom.Points(stage.GetDefaultPrim())
    np.testing.assert_array_equal(np.array(points.GetPointsAttr().Get(), dtype=np.float32).reshape(-1, 3), b["position"])
    np.testing.assert_array_equal(np.array(points.GetWidthsAttr().Get(), dtype=np.float32), 2 * b["radius"])
    np.testing.assert_array_equal(np.array(points.GetIdsAttr().Get(), dtype=np.uint64), b["id"])
    assert len(b["id"]) > 0


def test_water_written_by_pxr_gives_the_bubbles_of_the_same_particles_in_bgeo(tmp_path):
    # Each fixture frame as a stage of its own, as an export from Solaris or
    # Omniverse writes it: a Points prim under an Xform, with velocities,
    # ids and more, written by Pixar's library.
    from pxr import Gf, Sdf, Vt

    (tmp_path / "usd").mkdir()
    for f in sorted(FIXTURE.glob("ParticleData_Fluid_*.bgeo")):
        w = aerate.read(f)
        stage = Usd.Stage.CreateNew(str(tmp_path / "usd" / f"water_{f.stem.split('_')[-1]}.usda"))
        UsdGeom.SetStageUpAxis(stage, "Y")
        stage.SetTimeCodesPerSecond(25)
        root = UsdGeom.Xform.Define(stage, "/sim")
        stage.SetDefaultPrim(root.GetPrim())
        pts = UsdGeom.Points.Define(stage, "/sim/water")
        pts.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(w["position"], dtype=np.float32)))
        pts.GetVelocitiesAttr().Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(w["velocity"], dtype=np.float32)))
        pts.GetIdsAttr().Set(Vt.Int64Array.FromNumpy(np.ascontiguousarray(w["id"], dtype=np.int64)))
        pts.CreateWidthsAttr(Vt.FloatArray([0.04] * len(w["id"])))
        UsdGeom.PrimvarsAPI(pts.GetPrim()).CreatePrimvar("density", Sdf.ValueTypeNames.Float, "constant").Set(1000.0)
        # Another Points prim beside the water: --usd-prim names the water.
        UsdGeom.Points.Define(stage, "/sim/spray").GetPointsAttr().Set(Vt.Vec3fArray([Gf.Vec3f(0, 9, 0)]))
        stage.GetRootLayer().Save()
    run(tmp_path / "from-bgeo" / "b_####.bgeo", "--fps", "25")
    args = [cli(), "run", "-q", "-i", str(tmp_path / "usd" / "water_{}.usda"), "-o", str(tmp_path / "from-usd" / "b_####.bgeo"), "--fps", "25"]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode != 0 and "/sim/water, /sim/spray" in done.stderr, done.stderr
    done = subprocess.run(args + ["--usd-prim", "/sim/water"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in (tmp_path / "from-bgeo").glob("*.bgeo"))
    assert names and names == sorted(p.name for p in (tmp_path / "from-usd").glob("*.bgeo"))
    for name in names:
        assert (tmp_path / "from-bgeo" / name).read_bytes() == (tmp_path / "from-usd" / name).read_bytes(), name
    # And aerate.read gives our own stages back under the canonical names.
    run(tmp_path / "bubbles" / "b_####.usda", "--fps", "25")
    w = aerate.read(str(tmp_path / "bubbles" / "b_0041.usda"))
    assert set(w) >= {"position", "velocity", "id"}


def test_one_time_sampled_water_layer_written_by_pxr_is_the_sequence(tmp_path):
    # The whole fixture sequence in one layer, a time sample a frame, as a
    # Solaris USD ROP writes a frame range to one file: the same bubbles as
    # the BGEO frames, byte for byte.
    from pxr import Vt

    stage = Usd.Stage.CreateNew(str(tmp_path / "water.usda"))
    UsdGeom.SetStageUpAxis(stage, "Y")
    stage.SetTimeCodesPerSecond(25)
    pts = UsdGeom.Points.Define(stage, "/sim/water")
    frames = sorted(FIXTURE.glob("ParticleData_Fluid_*.bgeo"), key=lambda p: int(p.stem.split("_")[-1]))
    for f in frames:
        t = int(f.stem.split("_")[-1])
        w = aerate.read(f)
        pts.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(w["position"], dtype=np.float32)), t)
        pts.GetVelocitiesAttr().Set(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(w["velocity"], dtype=np.float32)), t)
        pts.GetIdsAttr().Set(Vt.Int64Array.FromNumpy(np.ascontiguousarray(w["id"], dtype=np.int64)), t)
    stage.SetStartTimeCode(39)
    stage.SetEndTimeCode(41)
    stage.GetRootLayer().Save()
    run(tmp_path / "from-bgeo" / "b_####.bgeo", "--fps", "25")
    args = [cli(), "run", "-q", "-i", str(tmp_path / "water.usda"), "-o", str(tmp_path / "from-usd" / "b_####.bgeo"), "--fps", "25"]
    done = subprocess.run(args, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    names = sorted(p.name for p in (tmp_path / "from-bgeo").glob("*.bgeo"))
    assert len(names) == 3 and names == sorted(p.name for p in (tmp_path / "from-usd").glob("*.bgeo"))
    for name in names:
        assert (tmp_path / "from-bgeo" / name).read_bytes() == (tmp_path / "from-usd" / name).read_bytes(), name
