"""rod.xdmf / rod.h5 read back by an independent reader: the XDMF's XML with the standard
library and its HDF5 datasets with h5py, not DOLFINx. Geometry, topology, every field at every
time value, and their values against summary.json."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
from scenes import cli

XI = "{https://www.w3.org/2001/XInclude}"


def read_xdmf(folder: Path, name: str = "rod") -> dict:
    """{"geometry", "topology", "fields": {field: [(time, values), ...]}} of DIR/name.xdmf."""
    root = ET.parse(folder / f"{name}.xdmf").getroot()
    h5 = h5py.File(folder / f"{name}.h5", "r")

    def data(item: ET.Element) -> np.ndarray:
        file, path = item.text.strip().split(":")
        assert file == f"{name}.h5"
        values = np.array(h5[path])
        shape = tuple(int(n) for n in item.get("Dimensions").split())
        assert values.shape == shape, (path, values.shape, shape)
        return values

    domain = root.find("Domain")
    mesh = domain.find("Grid[@GridType='Uniform']")
    out = {
        "geometry": data(mesh.find("Geometry/DataItem")),
        "topology": data(mesh.find("Topology/DataItem")),
        "fields": {},
    }
    for series in domain.findall("Grid[@GridType='Collection']"):
        assert series.get("CollectionType") == "Temporal"
        steps = []
        for grid in series.findall("Grid"):
            assert grid.find(f"{XI}include") is not None  # the mesh grid's geometry
            attribute = grid.find("Attribute")
            assert attribute.get("Name") == series.get("Name")
            assert attribute.get("Center") == "Node"
            steps.append((float(grid.find("Time").get("Value")), data(attribute.find("DataItem"))))
        out["fields"][series.get("Name")] = steps
    h5.close()
    return out


def test_static_series_reads_back(tmp_path: Path) -> None:
    """A cantilever under a tip force in 3 load steps: a polyline through all 17 vertices on
    the reference line, every field at load factors 0, 1/3, 2/3, 1, finite, one value per
    vertex; position at the tip vertex = summary.json's tip, displacement = position -
    geometry."""
    scene = tmp_path / "scene.toml"
    scene.write_text(
        "[rod]\nlength = 1.0\nelements = 16\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        '[[bc]]\nend = "start"\ntype = "clamped"\n'
        '[[load]]\ntype = "force"\nend = "end"\nvalue = [0.0, 2.0, 1.0]\n'
        "[analysis]\nload_steps = 3\n[output]\npng = false\n"
    )
    out = tmp_path / "out"
    proc = cli("run", str(scene), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    files = read_xdmf(out)
    geometry, topology = files["geometry"], files["topology"]
    assert geometry.shape == (17, 3) and topology.shape == (16, 2)
    assert np.allclose(geometry[:, 1:], 0.0) and np.allclose(
        np.sort(geometry[:, 0]), np.linspace(0, 1, 17)
    )
    # the cells form one polyline through every vertex
    degree = np.bincount(topology.ravel(), minlength=17)
    assert sorted(degree) == [1, 1] + [2] * 15
    lengths = np.linalg.norm(geometry[topology[:, 1]] - geometry[topology[:, 0]], axis=1)
    assert np.allclose(lengths, 1 / 16)
    assert {"position", "displacement"} <= set(files["fields"])
    for name, steps in files["fields"].items():
        times = [t for t, _ in steps]
        assert np.allclose(times, [0, 1 / 3, 2 / 3, 1]), name
        for _, values in steps:
            assert values.shape[0] == 17 and np.all(np.isfinite(values)), name
    tip = int(np.argmax(geometry[:, 0]))
    final = files["fields"]["position"][-1][1]
    assert np.allclose(final[tip], summary["tip"]["position"], rtol=0, atol=1e-12)
    displacement = files["fields"]["displacement"][-1][1]
    assert np.allclose(displacement, final - geometry, rtol=0, atol=1e-12)
    assert np.allclose(files["fields"]["position"][0][1], geometry, rtol=0, atol=1e-14)


def test_dynamic_series_times_read_back(tmp_path: Path) -> None:
    """A dynamic run's series holds the times it wrote (every output_every-th step) and the
    velocity; the last position is summary.json's tip."""
    scene = tmp_path / "swing.toml"
    scene.write_text(
        "[rod]\nlength = 1.0\nelements = 8\n[rod.stiffness]\nEA = 1e4\nEI = 1.0\n"
        '[rod.inertia]\nrhoA = 1.0\n[[bc]]\nend = "start"\ntype = "pinned"\n'
        '[[load]]\ntype = "gravity"\nvalue = [0.0, -10.0, 0.0]\n'
        '[analysis]\ntype = "dynamic"\nt_end = 0.1\ndt = 0.01\noutput_every = 2\n'
        "[output]\npng = false\n"
    )
    out = tmp_path / "out"
    proc = cli("run", str(scene), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    files = read_xdmf(out)
    assert "velocity" in files["fields"]
    times = [t for t, _ in files["fields"]["position"]]
    assert np.allclose(times, [0.0, 0.02, 0.04, 0.06, 0.08, 0.1])
    tip = int(np.argmax(files["geometry"][:, 0]))
    final = files["fields"]["position"][-1][1]
    assert np.allclose(final[tip], summary["tip"]["position"], rtol=0, atol=1e-12)
