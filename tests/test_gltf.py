"""Takes written as glTF 2.0 (``synth -o take.glb`` or ``take.gltf``): the Khronos glTF
validator finds no error, three.js' GLTFLoader and Blender's glTF importer read the
skeleton and every frame, and the joints (the glTF's nodes composed with its animation's
samples, here in numpy) are where the same take written as BVH puts them, in metres, to
1e-4 m. A take that cannot be written leaves the output as it was."""

import base64
import json
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from captures import MOCAP, SOURCES, capture
from cpgmotion import fit, read_bvh
from cpgmotion._native import InvalidInputError, synthetic_walk, write_gltf
from cpgmotion.files import atomic_write
from cpgmotion.fitting import save_model

ROOT = Path(__file__).resolve().parents[1]
WEB = ROOT / "web"
TESTS = ROOT / "tests"
BLENDER = shutil.which("blender")
NODE_READY = shutil.which("node") is not None and (WEB / "node_modules" / "gltf-validator").is_dir()
DURATION, FPS = 3.0, 30.0


def cli(*args) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cpgmotion.cli", *map(str, args)], capture_output=True, text=True, timeout=120
    )


@pytest.fixture(scope="module")
def takes(tmp_path_factory) -> dict:
    """The same take (the synthetic walk's model, a script with a speed change) written
    by ``synth`` as .glb, .gltf and .bvh."""
    folder = tmp_path_factory.mktemp("takes")
    model = folder / "model.json"
    save_model(fit(synthetic_walk()), model)
    script = folder / "script.toml"
    script.write_text("[[event]]\ntime = 1\nspeed = 1.4\nramp = 0.5\n")
    paths = {}
    for suffix in (".glb", ".gltf", ".bvh"):
        out = folder / f"take{suffix}"
        run = cli("synth", model, "-o", out, "--duration", DURATION, "--fps", FPS, "--script", script, "--seed", 3)
        assert run.returncode == 0, run.stderr
        assert f"wrote {out}: 90 frames" in run.stdout
        paths[suffix] = out
    return paths


def read_gltf(path: Path) -> tuple[dict, bytes]:
    """The JSON tree and the buffer of a .glb or .gltf file, read from the bytes."""
    data = path.read_bytes()
    if data[:4] == b"glTF":
        magic, version, length = struct.unpack_from("<4sII", data)
        assert (version, length) == (2, len(data))
        json_length, kind = struct.unpack_from("<I4s", data, 12)
        assert kind == b"JSON"
        tree = json.loads(data[20 : 20 + json_length])
        bin_length, kind = struct.unpack_from("<I4s", data, 20 + json_length)
        assert kind == b"BIN\0"
        return tree, data[28 + json_length : 28 + json_length + bin_length]
    tree = json.loads(data)
    uri = tree["buffers"][0]["uri"]
    prefix = "data:application/octet-stream;base64,"
    assert uri.startswith(prefix)
    return tree, base64.b64decode(uri[len(prefix) :])


def accessor(tree: dict, buffer: bytes, index: int) -> np.ndarray:
    """Accessor ``index`` as float32, shape (count, components)."""
    a = tree["accessors"][index]
    assert a["componentType"] == 5126
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4, "MAT4": 16}[a["type"]]
    view = tree["bufferViews"][a["bufferView"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    return np.frombuffer(buffer, "<f4", a["count"] * width, start).reshape(a["count"], width).astype(float)


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` (..., 3) rotated by unit quaternions ``q`` (..., 4), xyzw."""
    u, w = q[..., :3], q[..., 3:]
    t = 2 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Quaternion products a b, xyzw, shape (..., 4)."""
    (ax, ay, az, aw), (bx, by, bz, bw) = np.moveaxis(a, -1, 0), np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def gltf_world_positions(tree: dict, buffer: bytes) -> np.ndarray:
    """World positions of the skin's joints at every sample, shape (frames, joints, 3), m."""
    joints = tree["skins"][0]["joints"]
    animation = tree["animations"][0]
    frames = tree["accessors"][animation["samplers"][0]["input"]]["count"]
    nodes = tree["nodes"]
    translation = {j: np.tile(nodes[j].get("translation", [0, 0, 0]), (frames, 1)).astype(float) for j in joints}
    rotation = {j: np.tile([0.0, 0, 0, 1], (frames, 1)) for j in joints}
    for channel in animation["channels"]:
        out = accessor(tree, buffer, animation["samplers"][channel["sampler"]]["output"])
        target = channel["target"]
        {"translation": translation, "rotation": rotation}[target["path"]][target["node"]] = out
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    world = {}
    for j in joints:  # parents first
        if j in parent:
            t, q = world[parent[j]]
            world[j] = (t + rotate(q, translation[j]), multiply(q, rotation[j]))
        else:
            world[j] = (translation[j], rotation[j])
    return np.stack([world[j][0] for j in joints], axis=1)


def bvh_positions_m(path: Path) -> np.ndarray:
    """The BVH take's world positions, shape (frames, joints, 3), in metres."""
    motion = read_bvh(str(path))
    return motion.world_positions() * motion.length_unit()["metres"]


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_a_gltf_take_has_the_bvh_takes_joints_to_a_tenth_of_a_millimetre(takes, suffix):
    tree, buffer = read_gltf(takes[suffix])
    bvh = read_bvh(str(takes[".bvh"]))
    assert [tree["nodes"][j]["name"] for j in tree["skins"][0]["joints"]] == bvh.joint_names
    times = accessor(tree, buffer, tree["animations"][0]["samplers"][0]["input"])[:, 0]
    assert len(times) == bvh.frames == round(DURATION * FPS)
    assert np.abs(times - np.arange(bvh.frames) / FPS).max() < 1e-6
    assert all(s["interpolation"] == "LINEAR" for s in tree["animations"][0]["samplers"])
    ours = gltf_world_positions(tree, buffer)
    theirs = bvh_positions_m(takes[".bvh"])
    assert np.abs(ours - theirs).max() < 1e-4, np.abs(ours - theirs).max()
    # Metres: the hips of an adult walk about a metre up.
    assert 0.7 < ours[:, 0, 1].mean() < 1.2


@pytest.mark.skipif(not NODE_READY, reason="Node.js and web/node_modules (npm ci in web/) are needed")
@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_the_khronos_validator_and_three_js_read_the_take(takes, suffix):
    frame = 45
    run = subprocess.run(
        ["node", WEB / "tests" / "gltf_check.mjs", takes[suffix], str(frame)],
        cwd=WEB,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    found = json.loads(run.stdout)
    assert found["validator"]["errors"] == 0, found["validator"]["messages"]
    assert found["validator"]["warnings"] == 0, found["validator"]["messages"]
    bvh = read_bvh(str(takes[".bvh"]))
    assert found["skinnedMeshes"] == 1 and found["vertices"] > 0
    assert found["bones"] == bvh.joint_names
    assert found["animations"] == 1
    assert found["frames"] == bvh.frames
    assert found["duration"] == pytest.approx((bvh.frames - 1) / FPS, rel=1e-6)
    # three.js' own animation mixer and kinematics (float32) at a sample's time.
    theirs = bvh_positions_m(takes[".bvh"])[frame]
    assert np.abs(np.array(found["positions"]) - theirs).max() < 1e-4


@pytest.mark.skipif(not NODE_READY, reason="Node.js and web/node_modules (npm ci in web/) are needed")
@pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
@pytest.mark.parametrize("source", SOURCES)
def test_real_clips_pass_the_validator_and_three_js_agrees_on_every_joint(source, tmp_path):
    # A BVH capture (six channels on the root) and an ASF/AMC one (joints of 0 to 3 rotations).
    motion = capture(source).slice(0, 240)
    out = tmp_path / "clip.glb"
    with atomic_write(out, "wb") as fh:
        metres = write_gltf(fh, motion)
    frame = 200
    run = subprocess.run(
        ["node", WEB / "tests" / "gltf_check.mjs", out, str(frame)],
        cwd=WEB,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    found = json.loads(run.stdout)
    assert (found["validator"]["errors"], found["validator"]["warnings"]) == (0, 0), found["validator"]["messages"]
    assert found["bones"] == motion.joint_names
    assert found["frames"] == motion.frames
    ours = motion.world_positions()[frame] * metres
    assert np.abs(np.array(found["positions"]) - ours).max() < 1e-4


@pytest.mark.skipif(BLENDER is None, reason="Blender is needed (make test installs Debian's)")
def test_blenders_gltf_importer_reads_the_take(takes):
    # Blender keys the samples at its scene's 24 fps: its frame 24 is 1 s, sample 30.
    out = subprocess.run(
        [BLENDER, "-b", "--factory-startup", "--python", TESTS / "blender_reads_gltf.py", "--", takes[".glb"], "24"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = [line for line in out.stdout.splitlines() if line.startswith("BLENDER ")]
    if not lines and "No module named 'numpy'" in out.stdout + out.stderr:
        pytest.skip("Blender's glTF importer needs numpy (Debian: python3-numpy)")
    assert lines, out.stdout[-2000:] + out.stderr[-2000:]
    blender = json.loads(lines[0][len("BLENDER ") :])
    bvh = read_bvh(str(takes[".bvh"]))
    assert blender["names"] == bvh.joint_names
    assert blender["parents"] == [None if p < 0 else bvh.joint_names[p] for p in bvh.parents]
    assert blender["keys"] == bvh.frames
    start, end = blender["range"]
    assert (end - start) / blender["fps"] == pytest.approx((bvh.frames - 1) / FPS, rel=1e-5)
    ours = bvh_positions_m(takes[".bvh"])[30]
    z_up = np.stack([ours[:, 0], -ours[:, 2], ours[:, 1]], axis=1)
    assert np.abs(np.array(blender["heads"]) - z_up).max() < 1e-4


def test_a_take_that_cannot_be_written_leaves_the_file_as_it_was(tmp_path):
    walk = synthetic_walk()
    out = tmp_path / "take.glb"
    out.write_bytes(b"before")
    # Legs of no known unit's adult (a third of the walk's metres): no unit to guess.
    bvh = tmp_path / "tiny.bvh"
    text = walk.to_bvh()
    lines = [
        " ".join([*line.split()[:1], *(f"{float(v) / 3:g}" for v in line.split()[1:])])
        if line.strip().startswith("OFFSET")
        else line
        for line in text.splitlines()
    ]
    bvh.write_text("\n".join(lines) + "\n")
    tiny = read_bvh(str(bvh))
    with pytest.raises(InvalidInputError, match="length unit cannot be guessed") as error:
        with atomic_write(out, "wb") as fh:
            write_gltf(fh, tiny)
    assert "\n" not in str(error.value)
    assert out.read_bytes() == b"before"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.glb", "tiny.bvh"]
    # Given a unit, it is written.
    with atomic_write(out, "wb") as fh:
        assert write_gltf(fh, tiny, metres=0.5) == 0.5
    assert out.read_bytes()[:4] == b"glTF"


def test_synth_refuses_a_bad_take_in_one_line_and_keeps_the_output(takes, tmp_path):
    out = tmp_path / "take.gltf"
    out.write_text("before")
    model = takes[".glb"].parent / "model.json"
    run = cli("synth", model, "-o", out, "--duration", 1, "--speed", 99)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and "Traceback" not in run.stderr
    assert out.read_text() == "before"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["take.gltf"]
