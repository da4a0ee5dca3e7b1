#!/usr/bin/python3
"""How much zlib shrinks fem_driver's binary VTU, per node and per element, on shipped configs
(bench/RESULTS.md, "Output-size estimate of the binary VTU"; the constants of
fem_driver/assembly/memory_estimate.cpp's estimate_output_bytes).

    /usr/bin/python3 bench/fem_driver/vtu_size_estimate.py BUILD/bin/fem_driver CONFIG...

Runs each CONFIG for one step (results.h5 off) and reads its VTU's appended blocks: for the
point arrays (Points, PointData) and the cell arrays (Cells, CellData) the raw bytes and the
compressed bytes (the block headers counted), and the XML around them.
"""
import json
import re
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

fem_driver, configs = sys.argv[1], sys.argv[2:]
work = Path(tempfile.mkdtemp(prefix="polargrain_vtu_size_"))


def array_sizes(vtu):
    data = vtu.read_bytes()
    start = data.index(b'<AppendedData encoding="raw">')
    appended = data[data.index(b"_", start) + 1:]
    xml = data[:start].decode()
    groups = {"point": [0, 0], "cell": [0, 0]}
    section = None
    for line in xml.splitlines():
        if "<Points>" in line or "<PointData" in line:
            section = "point"
        elif "<Cells>" in line or "<CellData" in line:
            section = "cell"
        match = re.search(r'offset="(\d+)"', line)
        if match and section:
            offset = int(match.group(1))
            blocks, block, last = struct.unpack_from("<QQQ", appended, offset)
            compressed = struct.unpack_from(f"<{blocks}Q", appended, offset + 24)
            raw = (blocks - 1) * block + (last if last else block) if blocks else 0
            groups[section][0] += raw
            groups[section][1] += 24 + 8 * blocks + sum(compressed)
    return groups, len(data) - sum(g[1] for g in groups.values())


print(f"{'config':28s} {'nodes':>6s} {'quads':>6s} {'file':>9s} {'B/node raw':>10s} {'zlib':>6s} "
      f"{'B/quad raw':>10s} {'zlib':>6s} {'xml':>6s}")
for config in configs:
    out = work / Path(config).stem
    subprocess.run([fem_driver, config, "--log-level", "warn", "--set", f"output.dir={out}", "--set",
                    "loading.steps=1", "--set", "output.hdf5=false", "--set", "output.vtu_encoding=binary"],
                   check=True, stdout=subprocess.DEVNULL)
    summary = json.loads((out / "summary.json").read_text())
    nodes, elements = summary["n_nodes"], summary["n_elements"]
    vtu = out / "step_0001.vtu"
    groups, xml = array_sizes(vtu)
    (point_raw, point_zip), (cell_raw, cell_zip) = groups["point"], groups["cell"]
    print(f"{Path(config).name:28s} {nodes:6d} {elements:6d} {vtu.stat().st_size / 1e3:7.1f}kB "
          f"{point_raw / nodes:10.1f} {point_zip / point_raw:6.3f} {cell_raw / elements:10.1f} "
          f"{cell_zip / cell_raw:6.3f} {xml:6d}")
