"""The bindings against the library: cars, fleets, grounds, settings, scenario files."""

import csv
import subprocess

import numpy as np
import pytest

import wallwheel
from wallwheel import Fleet, Ground, Vehicle


def test_full_throttle_accelerates_along_the_heading():
    g = Ground.plane()
    car = Vehicle("bmw320i")
    car.place(g, x=1.0, z=2.0, heading=0.0)
    for _ in range(120):
        car.step(g, 1 / 60, throttle=1.0)
    s = car.state
    # Two seconds of throttle along +Z (heading 0), none sideways.
    assert s["velocity"][2] > 5.0 and abs(s["velocity"][0]) < 0.05
    assert s["time"] == pytest.approx(2.0)
    t = car.telemetry
    assert t["in_contact"].shape == (4,) and t["in_contact"].all()
    # Rear-wheel drive pitches the load back: rear wheels carry more than the front.
    assert t["load"][2:].sum() > t["load"][:2].sum()
    assert t["center"].shape == (4, 3)


def test_a_fleet_car_follows_the_same_bits_as_the_car_stepped_alone():
    g = Ground.plane(slope=0.05)
    n = 8
    fleet = Fleet(n, "sport")
    x = 10.0 * np.arange(n)
    fleet.place(g, x=x, z=0.0, heading=0.1 * np.arange(n), speed=3.0)
    throttle = np.linspace(0.1, 0.9, n)
    steer = np.linspace(-0.2, 0.2, n)
    alone = []
    for i in range(n):
        v = Vehicle("sport")
        v.place(g, x=x[i], z=0.0, heading=0.1 * i, speed=3.0)
        alone.append(v)
    for _ in range(90):
        fleet.step(g, 1 / 60, throttle=throttle, steer=steer, handbrake=False)
        for i, v in enumerate(alone):
            v.step(g, 1 / 60, throttle=throttle[i], steer=steer[i])
    for i, v in enumerate(alone):
        assert fleet.vehicle(i).hash() == v.hash()
    pos = fleet.state()["position"]
    assert pos.shape == (n, 3)
    np.testing.assert_array_equal(pos[3], alone[3].state["position"])
    # The cars drove differently.
    assert len(set(np.round(fleet.state()["velocity"][:, 2], 6))) == n
    assert fleet.telemetry()["load"].shape == (n, 4)


def test_a_heightfield_slope_is_the_plane_slope():
    slope = 0.1
    cell = 1.0
    xs = np.arange(81) * cell - 40.0
    heights = np.tile(-np.tan(slope) * xs, (81, 1))  # rows along +Z, columns along +X
    hf = Ground.heightfield(heights, cell, origin=(-40.0, -40.0))
    plane = Ground.plane(slope=slope)
    for x, z in [(0.0, 0.0), (12.3, -7.7), (-30.0, 25.5)]:
        h, n, surface, _ = hf.sample(x, z)
        hp, np_, _, _ = plane.sample(x, z)
        assert h == pytest.approx(hp, abs=1e-9)
        np.testing.assert_allclose(n, np_, atol=1e-9)
        assert surface == "asphalt"
    assert hf.sample(100.0, 0.0) is None
    # A car left alone on it rolls downhill (+X) like on the plane.
    cars = []
    for g in (hf, plane):
        v = Vehicle(settings={"rest_hold": False})
        v.place(g, heading=np.pi / 2)
        for _ in range(120):
            v.step(g, 1 / 60)
        cars.append(v.state["position"][0])
    assert cars[0] > 0.5 and cars[0] == pytest.approx(cars[1], rel=0.05)


def test_settings_are_dicts_with_the_library_keys():
    s = wallwheel.preset("sport")
    assert s["mass"] > 0 and "mu_max" in s and "max_steer" in s
    car = Vehicle("sport", settings={"mass": 1500.0, "mu_max": 0.8})
    got = car.settings
    assert got["mass"] == 1500.0 and got["mu_max"] == 0.8
    assert {k: v for k, v in got.items() if k not in ("mass", "mu_max")} == {
        k: v for k, v in s.items() if k not in ("mass", "mu_max")
    }
    # The whole dict goes back in unchanged.
    assert Vehicle("bmw320i", settings=s).settings == s
    assert {"bmw320i", "sport", "bench-box"} <= set(wallwheel.presets())
    for name in wallwheel.presets():
        assert Vehicle(name).settings == wallwheel.preset(name)
    assert "pacejka" in wallwheel.models()


def test_snapshots_continue_bit_identically():
    g = Ground.plane()
    a = Vehicle()
    a.place(g, speed=10.0)
    for _ in range(30):
        a.step(g, 1 / 60, steer=0.2, throttle=0.5)
    snap = a.snapshot()
    b = Vehicle()
    b.restore(snap)
    for v in (a, b):
        for _ in range(60):
            v.step(g, 1 / 60, steer=-0.1, throttle=0.7)
    assert a.hash() == b.hash()
    with pytest.raises(ValueError, match="data"):
        b.restore(snap[:-3])


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[k]) for r in body]) for k, name in enumerate(header)}


def test_run_scenario_equals_the_cli_for_every_scene(cli, scenes, tmp_path):
    for scene in scenes:
        out = tmp_path / "run.csv"
        subprocess.run([str(cli), "run", str(scene), "--out", str(out)], check=True, capture_output=True)
        want = read_csv(out)
        got = wallwheel.run_scenario(str(scene))
        assert list(got) == list(want), scene.name
        for name in want:
            assert got[name].dtype == np.float64
            # Bit for bit: the CSV's numbers are Rust's shortest round-trip form.
            assert np.array_equal(got[name], want[name]), f"{scene.name}: {name}"


def test_scenario_hash_equals_wallwheel_hash_for_every_scene(cli, scenes):
    for scene in scenes:
        want = subprocess.run([str(cli), "hash", str(scene)], check=True, capture_output=True, text=True)
        assert wallwheel.scenario_hash(str(scene)) == want.stdout.strip(), scene.name


BAD = [
    (lambda: Vehicle("warp"), ValueError, "preset"),
    (lambda: Vehicle(model="teleport"), ValueError, "model"),
    (lambda: Vehicle(settings={"mass": -1.0}), ValueError, "settings.mass"),
    (lambda: Vehicle(settings={"mass": float("nan")}), ValueError, "settings.mass"),
    (lambda: Vehicle(settings={"wings": 2}), ValueError, "settings.wings"),
    (lambda: Vehicle(settings={"mass": "heavy"}), ValueError, "settings.mass"),
    (lambda: Vehicle(settings=[1, 2]), TypeError, "settings"),
    (lambda: wallwheel.preset("warp"), ValueError, "name"),
    (lambda: Ground.plane(slope=2.0), ValueError, "slope"),
    (lambda: Ground.plane(surface="lava"), ValueError, "surface"),
    (lambda: Ground.plane(friction=-1.0), ValueError, "friction"),
    (lambda: Ground.plane(gravity=float("nan")), ValueError, "gravity"),
    (lambda: Ground.heightfield(np.zeros((1, 5)), 1.0), ValueError, "heights"),
    (lambda: Ground.heightfield(np.full((3, 3), np.nan), 1.0), ValueError, "heights"),
    (lambda: Ground.heightfield(np.zeros((3, 3)), 0.0), ValueError, "cell"),
    (lambda: Ground.heightfield(np.zeros((3, 3), dtype=np.int64), 1.0), TypeError, "heights"),
    (lambda: Ground.heightfield(np.zeros(9), 1.0), TypeError, "heights"),
    (lambda: Fleet(0), ValueError, "n"),
    (lambda: wallwheel.run_scenario("/no/such/file.toml"), FileNotFoundError, "path"),
    (lambda: wallwheel.scenario_hash("/no/such/file.toml"), FileNotFoundError, "path"),
]


@pytest.mark.parametrize("call, error, name", BAD)
def test_bad_arguments_raise_errors_naming_them(call, error, name):
    with pytest.raises(error, match=name):
        call()


def test_bad_step_and_place_arguments_name_them():
    g = Ground.plane()
    car = Vehicle()
    car.place(g)
    before = car.hash()
    for kwargs, name in [
        ({"dt": 0.5}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"dt": 1 / 60, "throttle": float("nan")}, "throttle"),
        ({"dt": 1 / 60, "steer": float("inf")}, "steer"),
    ]:
        with pytest.raises(ValueError, match=name):
            car.step(g, **kwargs)
    assert car.hash() == before
    with pytest.raises(ValueError, match="place"):
        car.place(g, x=float("nan"))
    hf = Ground.heightfield(np.zeros((3, 3)), 1.0)
    with pytest.raises(ValueError, match="no ground"):
        car.place(hf, x=50.0)
    fleet = Fleet(3)
    fleet.place(g, x=[0.0, 10.0, 20.0], z=0.0)
    with pytest.raises(ValueError, match="throttle"):
        fleet.step(g, 1 / 60, throttle=np.array([0.1, np.nan, 0.2]))
    with pytest.raises(ValueError, match="steer"):
        fleet.step(g, 1 / 60, steer=np.zeros(4))
    with pytest.raises(TypeError, match="brake"):
        fleet.step(g, 1 / 60, brake="hard")
    with pytest.raises(ValueError, match="x"):
        fleet.place(g, x=np.zeros(2), z=0.0)
    with pytest.raises(TypeError):
        fleet.step("ground", 1 / 60)


def _stub_literal(name):
    """The strings of the ``Literal[...]`` alias ``name`` in the type stubs."""
    import ast
    import pathlib

    stub = pathlib.Path(wallwheel.__file__).with_name("_wallwheel.pyi")
    for node in ast.parse(stub.read_text()).body:
        if isinstance(node, ast.Assign) and node.targets[0].id == name:
            return sorted(e.value for e in node.value.slice.elts)
    raise AssertionError(f"{name} is not in {stub}")


def test_the_stubs_name_every_preset_and_model():
    # An editor completes `Vehicle(preset=...)` from the stubs' Literal types: they must list
    # exactly what the library has.
    assert _stub_literal("PresetName") == sorted(wallwheel.presets())
    assert _stub_literal("ModelName") == sorted(wallwheel.models())
