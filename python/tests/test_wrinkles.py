"""The Python module against the command-line tool (the C++ on the same files), paper values, layouts
and bad input. Run by CTest (python_tests) with PYTHONPATH at the build's python/ folder,
WRINKLES_CLI at the built tool and WRINKLES_SOURCE_DIR at the repository."""

import csv
import io
import os
import subprocess
import threading

import numpy as np
import pytest

import wrinkles

SOURCE = os.environ.get("WRINKLES_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("WRINKLES_CLI", "wrinkles")
ASSETS = os.path.join(SOURCE, "assets")
REAL_FILES = [
    "blender/character.glb",
    "blender/sleeve.glb",
    "blender/squash.glb",
    "compressed/character_draco.glb",
    "compressed/sleeve_meshopt.glb",
]


def grid(n, scale=1.0):
    """An n x n grid of quads in the z = 0 plane, two triangles each: (positions, indices)."""
    xs, ys = np.meshgrid(np.arange(n + 1, dtype=np.float32), np.arange(n + 1, dtype=np.float32))
    positions = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size, np.float32)], axis=1) * np.float32(scale)
    v = np.arange((n + 1) * (n + 1), dtype=np.uint32).reshape(n + 1, n + 1)
    a, b, c, d = v[:-1, :-1].ravel(), v[:-1, 1:].ravel(), v[1:, :-1].ravel(), v[1:, 1:].ravel()
    indices = np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)])
    return positions.astype(np.float32), indices


def cli_weights(path, *args):
    """`wrinkles weights` as {node: float32 array in vertex order} (the CSV's %.9g reads back exactly)."""
    out = subprocess.run([CLI, "weights", path, *args], check=True, capture_output=True, text=True).stdout
    rows = list(csv.reader(io.StringIO(out)))
    header, rows = rows[0], rows[1:]
    columns = len(header) - 3
    by_node = {}
    for row in rows:
        by_node.setdefault(int(row[0]), []).append([float(x) for x in row[3:]])
    return {n: np.array(v, np.float32).reshape(-1) if columns == 1 else np.array(v, np.float32) for n, v in by_node.items()}


# ---- values -----------------------------------------------------------------------------------


def test_square_halved_in_x_compresses_by_one_half():
    # On paper: halving x halves every area, so s_f = (A - A/2) / A = 0.5 and every point average is 0.5.
    positions, indices = grid(3)
    topology = wrinkles.Topology(positions, indices)
    deformed = positions * np.array([0.5, 1, 1], np.float32)
    np.testing.assert_array_equal(topology.weights(deformed), np.full(16, 0.5, np.float32))
    np.testing.assert_array_equal(topology.face_weights(deformed), np.full(18, 0.5, np.float32))
    # Stretch: doubling x gives (A - 2A) / A = -1; gain_stretch 0.25 gives -0.25; a bias of 0.1 adds.
    stretched = positions * np.array([2, 1, 1], np.float32)
    np.testing.assert_array_equal(topology.weights(stretched, gain_stretch=0.25), np.full(16, -0.25, np.float32))
    bias = np.full(16, 0.1, np.float32)
    np.testing.assert_allclose(topology.weights(stretched, gain_stretch=0.25, bias=bias), np.full(16, -0.15, np.float32), rtol=1e-6)


def test_uv_seam_does_not_split_a_point():
    # Two triangles that share an edge only by position (a UV seam: duplicated vertices 3, 4).
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
    indices = np.array([[0, 1, 2], [3, 5, 4]], np.uint32)
    deformed = positions.copy()
    deformed[5] = [2, 2, 0]  # the second triangle stretches: its area goes from 0.5 to 1.5
    angle = wrinkles.Topology(positions, indices)
    index = wrinkles.Topology(positions, indices, smoothing="vertex-index")
    assert angle.point_count == 4 and angle.seam_vertex_count == 4
    w, w_index = angle.weights(deformed), index.weights(deformed)
    assert w[1] == w[3] and w[2] == w[4]            # welded: the seam's two sides agree
    assert w_index[1] == 0 and w_index[3] == -1     # by vertex index they tear apart
    # On paper: corner angles at vertex 1 are 45 degrees (face 0) and 45 degrees (face 1): (0 + -1) / 2.
    assert w[1] == pytest.approx(-0.5, abs=1e-7)


@pytest.mark.parametrize("name", REAL_FILES)
def test_character_weights_equal_the_tool(name):
    path = os.path.join(ASSETS, name)
    character = wrinkles.load(path)
    for time in (0.0, 0.5):
        expected = cli_weights(path, "--time", str(time))
        got = character.weights(time=time)
        assert sorted(got) == sorted(expected)
        for node, weights in got.items():
            np.testing.assert_array_equal(weights, expected[node], err_msg=f"{name} node {node} at {time} s")


@pytest.mark.parametrize(
    "options, args",
    [
        (dict(measure="edge"), ["--measure", "edge"]),
        (dict(measure="directional"), ["--measure", "directional"]),
        (dict(iterations=2, power=0.5), ["--iterations", "2", "--power", "0.5"]),
        (dict(attack=0.05, release=0.2, step=0.05), ["--temporal-attack", "0.05", "--temporal-release", "0.2", "--step", "0.05"]),
        (dict(smoothing="vertex-index", gain_compress=2.0), ["--smoothing", "vertex-index", "--gain-compress", "2"]),
    ],
)
def test_beyond_the_talk_equals_the_tool(options, args):
    path = os.path.join(ASSETS, "blender/character.glb")
    expected = cli_weights(path, "--time", "0.5", *args)
    got = wrinkles.load(path).weights(time=0.5, **options)
    for node, weights in got.items():
        np.testing.assert_array_equal(weights, expected[node], err_msg=str(options))


def test_topology_on_deformed_positions_equals_character_weights():
    character = wrinkles.load(os.path.join(ASSETS, "blender/sleeve.glb"))
    expected = character.weights(time=0.75)
    for part in character.parts:
        if not part["deformed"]:
            continue
        topology = wrinkles.Topology(part["rest"], part["indices"])
        deformed = character.deformed(part["node"], time=0.75)
        np.testing.assert_array_equal(topology.weights(deformed, bias=part["bias"]), expected[part["node"]])


def test_compact_precision_equals_the_tool_and_stays_within_its_bound():
    path = os.path.join(ASSETS, "blender/character.glb")
    character = wrinkles.load(path)
    expected = cli_weights(path, "--time", "1.04", "--precision", "compact")
    exact = character.weights(time=1.04)
    by_character = character.weights(time=1.04, precision="compact")
    assert sorted(by_character) == sorted(expected)
    for node, weights in by_character.items():
        np.testing.assert_array_equal(weights, expected[node])
    for part in character.parts:
        if not part["deformed"]:
            continue
        topology = wrinkles.Topology(part["rest"], part["indices"])
        deformed = character.deformed(part["node"], time=1.04)
        got = topology.weights(deformed, bias=part["bias"], precision="compact")
        np.testing.assert_array_equal(got, expected[part["node"]])
        assert 0 < np.abs(got - exact[part["node"]]).max() < 2e-4
    positions, indices = grid(3)
    with pytest.raises(ValueError, match="precision='compact' computes the talk's frame"):
        wrinkles.Topology(positions, indices).weights(positions, precision="compact", iterations=1)
    with pytest.raises(ValueError, match="precision must be exact or compact"):
        wrinkles.Topology(positions, indices).weights(positions, precision="half")


def test_temporal_state_steps_like_the_tool():
    # Frame by frame with one state equals the tool's simulation from 0 at the same step.
    path = os.path.join(ASSETS, "blender/character.glb")
    character = wrinkles.load(path)
    node = next(p for p in character.parts if p["deformed"])
    topology = wrinkles.Topology(node["rest"], node["indices"])
    state = wrinkles.TemporalState()
    previous = np.float32(0)
    step = float(np.float32(0.05))  # the tool's times: float(k * double(step)), step a float
    for k in range(11):
        t = np.float32(k * step)
        w = topology.weights(character.deformed(node["node"], time=t), bias=node["bias"], attack=0.05, release=0.2, state=state,
                             dt=t - previous)
        previous = t
    expected = character.weights(time=0.5, attack=0.05, release=0.2, step=0.05, nodes=[node["node"]])
    np.testing.assert_array_equal(w, expected[node["node"]])
    state.reset()
    assert not state.started


def test_layouts_read_in_place_and_copied_give_the_same_bits():
    positions, indices = grid(40)
    rng = np.random.default_rng(1)
    deformed = (positions + rng.normal(0, 0.1, positions.shape)).astype(np.float32)
    topology = wrinkles.Topology(positions, indices, block_faces=256)  # several blocks
    reference = topology.weights(deformed, threads=1)
    padded = np.zeros((deformed.shape[0], 5), np.float32)
    padded[:, 1:4] = deformed
    strided = padded[:, 1:4]                     # rows 20 bytes apart: read in place
    fortran = np.asfortranarray(deformed)        # columns packed: copied
    for layout in (strided, fortran, deformed.tolist()):
        np.testing.assert_array_equal(topology.weights(layout, threads=1), reference)
    for threads in (2, 3, 8):
        np.testing.assert_array_equal(topology.weights(deformed, threads=threads), reference)
    out = np.empty(positions.shape[0], np.float32)
    result = topology.weights(deformed, out=out)
    assert result is out or np.shares_memory(result, out)
    np.testing.assert_array_equal(out, reference)
    # int64 and int32 indices are converted.
    np.testing.assert_array_equal(wrinkles.Topology(positions, indices.astype(np.int64), block_faces=256).weights(deformed), reference)


def test_cooked_topology_round_trip():
    positions, indices = grid(10)
    topology = wrinkles.Topology(positions, indices)
    loaded = wrinkles.Topology.load(topology.save())
    deformed = positions * np.array([1, 0.7, 1], np.float32)
    np.testing.assert_array_equal(loaded.weights(deformed), topology.weights(deformed))
    broken = bytearray(topology.save())
    broken[len(broken) // 2] ^= 1
    with pytest.raises(wrinkles.Error) as error:
        wrinkles.Topology.load(bytes(broken))
    assert error.value.code == "invalid-data"
    with pytest.raises(ValueError, match="rest positions"):
        loaded.weights(deformed, measure="edge")


def test_two_python_threads_overlapping_give_the_same_bits():
    positions, indices = grid(120)
    rng = np.random.default_rng(2)
    frames = [(positions + rng.normal(0, 0.05, positions.shape)).astype(np.float32) for _ in range(4)]
    a, b = wrinkles.Topology(positions, indices), wrinkles.Topology(positions, indices, smoothing="uniform")
    expected = {(id(t), k): t.weights(f, threads=1) for t in (a, b) for k, f in enumerate(frames)}
    failures = []

    def run(topology):
        for _ in range(5):
            for k, f in enumerate(frames):
                if not np.array_equal(topology.weights(f, threads=2), expected[(id(topology), k)]):
                    failures.append((id(topology), k))

    threads = [threading.Thread(target=run, args=(t,)) for t in (a, b, a)]  # two on one topology too
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert failures == []


def normal_map(rng, size, tilt):
    """A random 8-bit RGB normal map (codes of unit normals tilted by up to `tilt`)."""
    n = np.concatenate([rng.uniform(-tilt, tilt, (size, size, 2)), np.ones((size, size, 1))], axis=2)
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return np.round((n * 0.5 + 0.5) * 255).astype(np.uint8)


def test_composite_equals_the_tool(tmp_path):
    # The same bake through the tool (PNG files) and through the module (arrays): the same bytes.
    rng = np.random.default_rng(3)
    base, stretch, compress = normal_map(rng, 32, 0.3), normal_map(rng, 32, 0.8), normal_map(rng, 16, 0.8)
    mask = rng.integers(0, 256, (32, 32, 2), dtype=np.uint8)
    files = {}
    for name, image in dict(base=base, stretch=stretch, compress=compress, mask=mask).items():
        files[name] = os.path.join(tmp_path, name + ".png")
        wrinkles.write_image(files[name], image)
        np.testing.assert_array_equal(wrinkles.read_image(files[name]), image if image.ndim == 3 else image[..., None])
    out = os.path.join(tmp_path, "out.png")
    subprocess.run([CLI, "composite", "--base", files["base"], "--stretch", files["stretch"], "--compress", files["compress"],
                    "--mask", files["mask"], "--weights", "0.7,-0.4", "--out", out], check=True, capture_output=True)
    got = wrinkles.composite(base, [stretch, compress], masks=[mask], weights=[0.7, -0.4])
    np.testing.assert_array_equal(got, wrinkles.read_image(out))
    # Zero weights give the base back, texel for texel.
    np.testing.assert_array_equal(wrinkles.composite(base, [stretch, compress], masks=[mask], weights=[0.0, 0.0]), base)


def test_rig_bake_equals_the_tool(tmp_path):
    rig = os.path.join(tmp_path, "rig.json")
    subprocess.run([CLI, "rig", "init", os.path.join(ASSETS, "blender/character.glb"), "--out", rig, "--size", "32"],
                   check=True, capture_output=True)
    rng = np.random.default_rng(4)
    for name in os.listdir(tmp_path):  # paint the placeholders: tilted maps, random masks
        path = os.path.join(tmp_path, name)
        if name.endswith("_stretch.png") or name.endswith("_compress.png"):
            wrinkles.write_image(path, normal_map(rng, 32, 0.8))
        elif "mask" in name and name.endswith(".png"):
            shape = wrinkles.read_image(path).shape
            wrinkles.write_image(path, rng.integers(0, 256, shape, dtype=np.uint8))
    character = wrinkles.load(rig)
    assert character.has_rig
    for time in (0.0, 0.6):
        out = os.path.join(tmp_path, f"bake{time}.png")
        subprocess.run([CLI, "composite", "--rig", rig, "--time", str(time), "--out", out], check=True, capture_output=True)
        np.testing.assert_array_equal(character.bake(time=time), wrinkles.read_image(out))


# ---- bad input ----------------------------------------------------------------------------------


def test_bad_arrays_raise_with_the_reason():
    positions, indices = grid(2)
    topology = wrinkles.Topology(positions, indices)
    cases = [
        (TypeError, "float32", lambda: wrinkles.Topology(positions.astype(np.float64), indices)),
        (ValueError, r"shape \(N, 3\)", lambda: wrinkles.Topology(positions[:, :2], indices)),
        (TypeError, "integer", lambda: wrinkles.Topology(positions, indices.astype(np.float32))),
        (ValueError, r"shape \(F, 3\)", lambda: wrinkles.Topology(positions, indices.reshape(-1))),
        (ValueError, "out of range", lambda: wrinkles.Topology(positions, indices + 100)),
        (ValueError, "negative", lambda: wrinkles.Topology(positions, indices.astype(np.int32) - 5)),
        (ValueError, "smoothing must be", lambda: wrinkles.Topology(positions, indices, smoothing="bilinear")),
        (ValueError, "rows, but the topology has 9 vertices", lambda: topology.weights(positions[:4])),
        (ValueError, "bias has 3 rows", lambda: topology.weights(positions, bias=np.zeros(3, np.float32))),
        (ValueError, "measure must be", lambda: topology.weights(positions, measure="volume")),
        (ValueError, "power must be", lambda: topology.weights(positions, power=-1.0)),
        (ValueError, "needs state", lambda: topology.weights(positions, attack=0.1)),
        (ValueError, "needs UVs", lambda: topology.weights(positions, measure="directional")),
        (ValueError, "threads must be", lambda: topology.weights(positions, threads=0)),
        (TypeError, "out must be a float32", lambda: topology.weights(positions, out=np.zeros(9, np.float64))),
        (ValueError, "out must have shape", lambda: topology.weights(positions, out=np.zeros(8, np.float32))),
        (TypeError, "uint8 or uint16", lambda: wrinkles.composite(np.zeros((4, 4, 3), np.float32), [], weights=[])),
        (ValueError, "two maps", lambda: wrinkles.composite(np.zeros((4, 4, 3), np.uint8), [np.zeros((4, 4, 3), np.uint8)], weights=[0.5])),
    ]
    for kind, text, call in cases:
        with pytest.raises(kind, match=text):
            call()


def test_temporal_state_of_another_mesh_is_refused():
    p1, i1 = grid(2)
    p2, i2 = grid(3)
    state = wrinkles.TemporalState()
    wrinkles.Topology(p1, i1).weights(p1, attack=0.1, state=state, dt=0.1)
    with pytest.raises(ValueError, match="another mesh"):
        wrinkles.Topology(p2, i2).weights(p2, attack=0.1, state=state, dt=0.1)


def test_bad_files_raise_with_the_file_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.glb"):
        wrinkles.load(os.path.join(tmp_path, "missing.glb"))
    truncated = os.path.join(tmp_path, "truncated.glb")
    with open(os.path.join(ASSETS, "blender/character.glb"), "rb") as f:
        data = f.read()
    with open(truncated, "wb") as f:
        f.write(data[: len(data) // 2])
    with pytest.raises(wrinkles.Error, match="truncated.glb") as error:
        wrinkles.load(truncated)
    assert error.value.code in ("data-too-short", "invalid-data")
    character = wrinkles.load(os.path.join(ASSETS, "blender/character.glb"))
    with pytest.raises(ValueError, match="no animation"):
        character.weights(animation="dance")
    with pytest.raises(ValueError, match="no mesh node"):
        character.deformed("Tail")
    with pytest.raises(ValueError, match="a rig"):
        character.bake()
    with pytest.raises(TypeError, match="animation must be"):
        character.weights(animation=1.5)
    with pytest.raises(TypeError, match="nodes must be"):
        character.weights(nodes=1.5)
    # One node by name or index is taken as that node, not as a sequence of characters.
    head = next(p["node"] for p in character.parts if p["name"] == "Head")
    assert list(character.weights(nodes="Head")) == [head] == list(character.weights(nodes=head))


# ---- a scattered file: the loader reorders its vertices, the module hands out the file's order ---------


def write_glb(path, positions, indices, deltas):
    """A .glb of one mesh with one morph target at weight 1 (so it deforms without a skin)."""
    import json
    import struct

    blobs = [positions.astype("<f4").tobytes(), deltas.astype("<f4").tobytes(), indices.astype("<u4").tobytes()]
    offsets = np.cumsum([0] + [len(b) for b in blobs])
    n = len(positions)
    gltf = {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": int(offsets[-1])}],
        "bufferViews": [{"buffer": 0, "byteOffset": int(offsets[i]), "byteLength": len(b)} for i, b in enumerate(blobs)],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3",
             "min": positions.min(0).tolist(), "max": positions.max(0).tolist()},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3",
             "min": deltas.min(0).tolist(), "max": deltas.max(0).tolist()},
            {"bufferView": 2, "componentType": 5125, "count": int(indices.size), "type": "SCALAR"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 2, "targets": [{"POSITION": 1}]}],
                    "weights": [1.0]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }
    text = json.dumps(gltf).encode()
    text += b" " * (-len(text) % 4)
    body = b"".join(blobs)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(body)))
        f.write(struct.pack("<II", len(text), 0x4E4F534A) + text)
        f.write(struct.pack("<II", len(body), 0x004E4942) + body)


def test_a_scattered_files_arrays_come_in_the_files_order(tmp_path):
    # A 130 x 130 grid (17,161 vertices, more than meshoptimizer's simulated fetch cache holds) with its
    # vertices shuffled: the loader reorders them (inspect says so), and `parts`, `deformed` and
    # `weights` are in the file's numbering: rest and indices are the file's exactly, and the weights
    # equal a Topology built on the file's arrays and `wrinkles weights`' rows.
    positions, indices = grid(130)
    rng = np.random.default_rng(11)
    shuffle = rng.permutation(len(positions))  # file vertex k is grid vertex shuffle[k]
    rename = np.empty_like(shuffle)
    rename[shuffle] = np.arange(len(shuffle))
    positions, indices = positions[shuffle], rename[indices].astype(np.uint32)
    deltas = np.zeros_like(positions)
    deltas[:, 0] = 2.0 * np.sin(positions[:, 0] * 0.2)  # a ripple along x: area scale 1 + 0.4 cos(0.2 x)
    path = str(tmp_path / "scattered.glb")
    write_glb(path, positions, indices, deltas)
    inspect = subprocess.run([CLI, "inspect", path], check=True, capture_output=True, text=True).stdout
    assert "read in a kernel-friendly order" in inspect
    character = wrinkles.load(path)
    part = character.parts[0]
    np.testing.assert_array_equal(part["rest"], positions)
    np.testing.assert_array_equal(part["indices"], indices.reshape(-1, 3))
    # A mesh without a skin deforms relative to its anchor, the centre of its rest bounds.
    anchor = 0.5 * (positions.min(0) + positions.max(0))
    deformed = character.deformed(part["node"])
    np.testing.assert_allclose(deformed, positions + deltas - anchor, atol=1e-5)
    # The file's arrays and the module's deformed positions, in the file's order: the same weights
    # (summed in another vertex order inside the loader's topology: within a float rounding).
    expected = wrinkles.Topology(positions, indices).weights(deformed)
    got = character.weights()[part["node"]]
    assert np.abs(expected).max() > 0.3
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(cli_weights(path)[part["node"]], got)
