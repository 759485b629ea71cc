"""`import tyre_ring` stays light: scipy, matplotlib, xarray (and what they pull in) load when a
function that needs them is used, not at import; so does the command for its light sub-commands."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("scipy", "matplotlib", "xarray", "pandas", "dask", "zarr", "pyuff")


def loaded_after(statement: str) -> list[str]:
    """The heavy top-level packages in sys.modules after ``statement``, in a fresh interpreter."""
    code = (
        f"import json, sys\n{statement}\nprint(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}})))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return [m for m in json.loads(done.stdout.splitlines()[-1]) if m in HEAVY]


@pytest.mark.parametrize("statement", ["import tyre_ring", "import tyre_ring.cli"])
def test_the_import_loads_no_heavy_package(statement: str) -> None:
    assert loaded_after(statement) == []


def test_the_lazy_names_still_work() -> None:
    heavy = loaded_after(
        "import tyre_ring as tr\n"
        "assert tr.signal.__name__ == 'tyre_ring.signal' and tr.measure.__name__ == 'tyre_ring.measure'\n"
        "from tyre_ring import identify_records, RecordsIdentification, signal\n"
        "assert identify_records.__module__ == 'tyre_ring.identify.records'"
    )
    assert "scipy" in heavy  # loaded now, on use
