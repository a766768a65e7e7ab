"""Reader of the viewer's recording format (src/recording.rs), written apart
from the Rust reader so the tests check the file, not the code that wrote it."""
import pathlib
import struct

import numpy as np

MAGIC = b"TAEROREC"


def read(path) -> dict:
    """The recording at `path` as a dict: header fields and per-frame arrays
    (t [F], positions [F, nodes, 3], tensions [F, elements], desired [F, 3],
    wind [F, 3], focal_plane [F], out_of_plane [F]); raises ValueError when the
    file is not a finished recording."""
    b = pathlib.Path(path).read_bytes()
    if b[:8] != MAGIC:
        raise ValueError(f"{path}: not a recording")
    o = 8

    def take(fmt):
        nonlocal o
        v = struct.unpack_from("<" + fmt, b, o)
        o += struct.calcsize("<" + fmt)
        return v if len(v) > 1 else v[0]

    version = take("I")
    if version != 1:
        raise ValueError(f"{path}: version {version}")
    prec = take("B")
    n_title = take("I")
    title = b[o:o + n_title].decode()
    o += n_title
    nodes = take("I")
    cables = []
    for _ in range(take("I")):
        kind, number, n = take("BII")
        cables.append({"kind": "tether" if kind == 0 else "leash", "number": number,
                       "elements": [take("II") for _ in range(n)]})
    bodies = []
    for _ in range(take("I")):
        kind, node, radius = take("BId")
        bodies.append({"kind": "payload" if kind == 0 else "aerostat", "node": node, "radius_m": radius})
    winches = [take("3d") for _ in range(take("I"))]
    hemisphere = take("d")
    n_el = sum(len(c["elements"]) for c in cables)
    pos_t = np.dtype("<f4" if prec == 4 else "<f8")
    frame = np.dtype([("tag", "S4"), ("t", "<f8"), ("pos", pos_t, (nodes, 3)), ("ten", "<f4", (n_el,)),
                      ("desired", "<f8", (3,)), ("wind", "<f8", (3,)), ("fp", "<f8"), ("oop", "<f8")])
    count = (len(b) - o - 12) // frame.itemsize
    if count < 0 or o + count * frame.itemsize + 12 != len(b) or b[-12:-8] != b"END\0":
        raise ValueError(f"{path}: truncated or corrupt (no end tag where expected)")
    if struct.unpack_from("<Q", b, len(b) - 8)[0] != count:
        raise ValueError(f"{path}: the end tag's frame count differs")
    f = np.frombuffer(b, dtype=frame, count=count, offset=o)
    if count and not (f["tag"] == b"FRAM").all():
        raise ValueError(f"{path}: a frame without its tag")
    return {
        "title": title, "nodes": nodes, "cables": cables, "bodies": bodies, "winches": winches,
        "hemisphere_radius_m": hemisphere,
        "t": f["t"].copy(), "positions": f["pos"].astype(float), "tensions": f["ten"].astype(float),
        "desired": f["desired"].copy(), "wind": f["wind"].copy(),
        "focal_plane": f["fp"].copy(), "out_of_plane": f["oop"].copy(),
    }
