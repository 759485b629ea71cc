"""UFF dataset 58 (ASCII) and 58b (binary) records, through pyuff: reading and writing."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from tyre_ring.errors import InvalidParameterError

from ._files import _fail, _open_uff
from ._records import _TIME_UNITS, QUANTITY_UNITS, UFF_FUNCTION_KINDS, Record, Records

_KIND_TO_UFF = {v: k for k, v in UFF_FUNCTION_KINDS.items()}
_PYUFF_WRITABLE = {0, 1, 2, 3, 4, 6, 9}
_UFF_MARK = "tyre-ring kind="
#: unit label → UFF specific data type (ordinate or abscissa), for files other programs read well.
_UFF_DATA_TYPES = {
    QUANTITY_UNITS[quantity]: code
    for quantity, code in (
        ("displacement", 8),
        ("velocity", 11),
        ("acceleration", 12),
        ("force", 13),
        ("pressure", 15),
        ("time", 17),
        ("frequency", 18),
    )
}


def _clean_label(s: Any) -> str:
    txt = str(s).strip()
    if txt.upper() == "NONE":
        return ""
    return txt.replace("\ufffd", "?")


def _read_uff(p: Path) -> Records:
    uff, types = _open_uff(p)
    idx = [i for i, t in enumerate(types) if t == 58]
    if not idx:
        if types:
            found = ", ".join(str(t) for t in dict.fromkeys(types))
            raise _fail(
                p,
                f"a UFF file with no function records (no dataset 58): it holds datasets {found} "
                "(geometry, units, ...) only",
            )
        raise _fail(p, "not a UFF file: no datasets found (no '    -1' delimited blocks)")
    try:
        sets = uff.read_sets(idx if len(idx) > 1 else idx[0])
    except Exception as exc:
        raise _fail(p, f"a dataset 58 cannot be read: {exc}") from exc
    if isinstance(sets, dict):
        sets = [sets]
    recs: list[Record] = []
    for n_set, d in enumerate(sets):
        try:
            recs.append(_uff_to_record(d))
        except (KeyError, TypeError, ValueError) as exc:
            raise _fail(p, f"function record {n_set} is malformed: {exc}") from exc
    return Records(recs, str(p))


def _uff_to_record(d: dict[str, Any]) -> Record:
    func_type = int(d.get("func_type", 0))
    kind = UFF_FUNCTION_KINDS.get(func_type, "general")
    id1, id2 = _clean_label(d.get("id1", "")), _clean_label(d.get("id2", ""))
    if id2.startswith(_UFF_MARK):
        kind = id2[len(_UFF_MARK) :].strip()
        name = id1
    else:
        ent = _clean_label(d.get("rsp_ent_name", ""))
        name = ent or id1 or f"node {d.get('rsp_node', 0)}"
    unit = _clean_label(d.get("ordinate_axis_units_lab", "")) or _clean_label(d.get("ordinate_axis_lab", ""))
    denom = _clean_label(d.get("orddenom_axis_units_lab", ""))
    if denom and not id2.startswith(_UFF_MARK):
        unit = f"({unit})/{denom}" if unit else f"1/{denom}"
    ab_unit = _clean_label(d.get("abscissa_axis_units_lab", ""))
    if kind == "time":
        ab_unit = "s" if not ab_unit or ab_unit.lower() in _TIME_UNITS else ab_unit
    else:
        ab_unit = ab_unit or "Hz"
    values = np.asarray(d["data"])
    if np.iscomplexobj(values) and kind in {"time", "psd", "auto_spectrum", "coherence", "esd"}:
        if not np.any(values.imag):
            values = values.real
    ref = _clean_label(d.get("ref_ent_name", ""))
    rsp_node = d.get("rsp_node")
    ref_node = d.get("ref_node")
    # node 0 is "none" in most exports but element 0 in ours, which always name the reference
    known = ref_node is not None and (int(ref_node) > 0 or bool(ref)) and kind != "time"
    ref_node = int(ref_node) if known and ref_node is not None else None
    return Record(
        name,
        np.asarray(d["x"], dtype=np.float64),
        values,
        kind=kind,
        unit=unit,
        abscissa_unit=ab_unit,
        node=int(rsp_node) if rsp_node is not None else None,
        reference=ref,
        reference_node=ref_node,
    )


def _ascii(s: str, width: int, what: str, p: Path) -> str:
    enc = s.encode("ascii", "replace").decode("ascii")
    if len(enc) > width:
        raise InvalidParameterError(f"{p}: {what} {s!r} is longer than UFF's {width} characters")
    return enc or "NONE"


def _write_uff(p: Path, recs: Records, binary: bool) -> None:
    sets = []
    for r in recs:
        if len(r) < 2:
            raise InvalidParameterError(f"{p}: record {r.name!r}: UFF needs at least 2 points")
        func_type = _KIND_TO_UFF[r.kind]
        if func_type not in _PYUFF_WRITABLE:
            func_type = 0
        even = r.step is not None
        unit = _ascii(r.unit, 20, "unit", p) if r.unit else "NONE"
        ab_unit = r.abscissa_unit or ("s" if r.kind == "time" else "Hz")
        d: dict[str, Any] = {
            "type": 58,
            "binary": 1 if binary else 0,
            "id1": _ascii(r.name, 80, "name", p),
            "id2": _UFF_MARK + r.kind,
            "id3": "NONE",
            "id4": _ascii(r.reference, 80, "reference", p) if r.reference else "NONE",
            "id5": "NONE",
            "func_type": func_type,
            "rsp_ent_name": _ascii(r.name[:10], 10, "name", p),
            "rsp_node": int(r.node) if r.node is not None else 0,
            "rsp_dir": 0,
            "ref_ent_name": _ascii(r.reference[:10], 10, "reference", p) if r.reference else "NONE",
            "ref_node": int(r.reference_node) if r.reference_node is not None else 0,
            "ref_dir": 0,
            "abscissa_spacing": 1 if even else 0,
            "abscissa_min": float(r.abscissa[0]),
            "abscissa_inc": float(r.step) if even and r.step is not None else 0.0,
            "abscissa_spec_data_type": _UFF_DATA_TYPES.get(ab_unit, 0),
            "abscissa_axis_lab": "Time" if r.kind == "time" else "Frequency",
            "abscissa_axis_units_lab": _ascii(ab_unit, 20, "abscissa unit", p),
            "ordinate_spec_data_type": _UFF_DATA_TYPES.get(r.unit, 0),
            "ordinate_axis_lab": _ascii(r.unit[:20], 20, "unit", p) if r.unit else "NONE",
            "ordinate_axis_units_lab": unit,
            "orddenom_spec_data_type": 0,
            "orddenom_axis_lab": "NONE",
            "orddenom_axis_units_lab": "NONE",
            "z_axis_spec_data_type": 0,
            "z_axis_axis_lab": "NONE",
            "z_axis_axis_units_lab": "NONE",
            "z_axis_value": 0.0,
            "x": np.asarray(r.abscissa, dtype=np.float64),
            "data": np.array(r.values),
        }
        sets.append(d)
    chunks: list[bytes] = []
    for d in sets:
        chunks.append(_uff58_bytes(d, binary))
    p.write_bytes(b"".join(chunks))


def _uff58_bytes(d: dict[str, Any], binary: bool) -> bytes:
    """One dataset 58 (ASCII) or 58b (binary, little-endian doubles) as bytes.

    The header lines are pyuff's own, from its public writer (``UFF.write_sets``, ASCII, into a
    temporary file); the binary body is written here, because pyuff's binary writer reopens the
    file (truncating it in overwrite mode and leaving handles open).
    """
    import tempfile

    import pyuff

    try:
        with tempfile.TemporaryDirectory(prefix="tyre-ring-uff-") as tmp:
            ascii_path = Path(tmp) / "record.uff"
            pyuff.UFF(str(ascii_path)).write_sets(dict(d, binary=0), mode="overwrite", force_double=True)
            text = ascii_path.read_text(encoding="ascii", errors="replace")
    except Exception as exc:
        raise InvalidParameterError(f"cannot write record {d.get('id1', '')!r} as UFF: {exc}") from exc
    if not binary:
        return text.encode("ascii", "replace")
    lines = text.split("\n")
    x = np.asarray(d["x"], dtype=np.float64)
    v = np.asarray(d["data"])
    even = bool(d["abscissa_spacing"])
    if np.iscomplexobj(v):
        cols = [v.real, v.imag] if even else [x, v.real, v.imag]
    else:
        cols = [v] if even else [x, v]
    body = np.stack([np.asarray(c, dtype="<f8") for c in cols], axis=1).ravel().tobytes()
    head = f"{-1:6d}\n{58:6d}b{1:6d}{2:6d}{11:12d}{len(body):12d}{0:6d}{0:6d}{0:12d}{0:12d}\n"
    header = head + "\n".join(lines[2:13]) + "\n"
    return header.encode("ascii", "replace") + body + f"{-1:6d}\n".encode("ascii")
