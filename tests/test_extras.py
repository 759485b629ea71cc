"""A missing optional extra (plot, sweep, dask) is a sentence naming the extra, the missing module and
the pip line, exit 1: each module of each extra hidden in turn (None in sys.modules, as if it were
not installed), in a fresh interpreter, every command and function that needs it called."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys
from pathlib import Path

import pytest

import tyre_ring as tr
from tyre_ring._extras import EXTRAS, MissingExtraError, require

#: Run in a fresh interpreter: hide a module, call what needs its extra, report how each ended.
HIDE_AND_CALL = r"""
import contextlib, io, json, sys
extra, module, folder = sys.argv[1:]
for name in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
    del sys.modules[name]
sys.modules[module] = None  # an import of it now fails as if it were not installed

import numpy as np
import tyre_ring as tr
from tyre_ring import cli
from tyre_ring._extras import MissingExtraError

TYRE = tr.Tyre.preset("pirelli-175-70-r13")
config, store = f"{folder}/map.toml", f"{folder}/map.zarr"
with open(config, "w") as f:
    f.write('[sweep]\nanalysis = "critical_speed"\n[grid]\npressure_mpa = [0.2]\n')

def spec():
    from tyre_ring.sweep import load_config
    return load_config(config)

def run_sweep(client=None):
    from tyre_ring.sweep import run_sweep
    return run_sweep(spec(), store, client=client, progress=False)

def open_results():
    from tyre_ring.sweep import open_results
    return open_results(store)

def records_to_xarray():
    from tyre_ring.io import Records
    return Records.from_array(np.zeros((8, 2)), 100.0).to_xarray()

def plot_rotating_comparison():
    from tyre_ring.plot import plot_rotating_comparison
    return plot_rotating_comparison()

def import_animate():
    from tyre_ring import animate

def import_report():
    from tyre_ring import report

CALLS = {
    "plot": {
        "tr.plot": lambda: tr.plot.table1,
        "import animate": import_animate,
        "import report": import_report,
        "plot_rotating_comparison": plot_rotating_comparison,
    },
    "sweep": {
        "run_sweep": run_sweep,
        "open_results": open_results,
        "Run.to_xarray": lambda: tr.simulate(TYRE, tr.Hammer(), duration=1e-3).to_xarray(),
        "Records.to_xarray": records_to_xarray,
    },
    "dask": {"run_sweep(client=...)": lambda: run_sweep(client="tcp://127.0.0.1:1")},
}
COMMANDS = {
    "plot": [
        ["hammer", "--duration-s", "0.001", "--plot", f"{folder}/f.png"],
        ["hammer", "--duration-s", "0.001", "--animate", f"{folder}/f.gif"],
        ["demo", "--out", f"{folder}/demo", "--quick"],
    ],
    "sweep": [["sweep", "--config", config, "--out", store], ["sweep", "--verify", store]],
    "dask": [
        ["sweep", "--config", config, "--out", store, "--local-cluster", "1"],
        ["sweep", "--config", config, "--out", store, "--scheduler", "tcp://127.0.0.1:1"],
    ],
}
found = {}
for label, call in CALLS[extra].items():
    try:
        call()
        found[label] = "no error"
    except MissingExtraError as exc:
        found[label] = {
            "extra": exc.extra, "name": exc.name, "message": str(exc), "import": isinstance(exc, ImportError)
        }
    except BaseException as exc:
        found[label] = f"{type(exc).__name__}: {exc}"
for argv in COMMANDS[extra]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli.main(argv)
    label = " ".join(argv[:1] + [a for a in argv[1:] if a.startswith("--")])
    found[label] = {"code": code, "stderr": err.getvalue()}
print(json.dumps(found))
"""

#: the functions that need one module of their extra only: they work without the others
NEEDS_ONLY = {"Run.to_xarray": "xarray", "Records.to_xarray": "xarray"}
HIDDEN = [(extra, module) for extra, modules in EXTRAS.items() for module in modules]


@pytest.mark.parametrize(("extra", "module"), HIDDEN, ids=[f"{e}-{m}" for e, m in HIDDEN])
def test_a_hidden_extra_is_a_sentence_with_the_pip_line(tmp_path: Path, extra: str, module: str) -> None:
    proc = subprocess.run(
        [sys.executable, "-c", HIDE_AND_CALL, extra, module, str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    found = json.loads(proc.stdout)
    pip = f"pip install 'tyre-ring[{extra}]'"
    for label, what in found.items():
        if "code" in what:  # a command: one line, exit 1
            assert what["code"] == 1, (label, what)
            err = what["stderr"]
            assert err.startswith("tyre-ring: error: ") and err.count("\n") == 1, (label, err)
            assert pip in err and module in err and "unexpected" not in err, (label, err)
        elif NEEDS_ONLY.get(label, module) != module:
            assert what == "no error", (label, what)
        else:  # a function: MissingExtraError, an ImportError too
            assert isinstance(what, dict), (label, what)
            assert what["extra"] == extra and what["name"] == module and what["import"], (label, what)
            assert pip in what["message"] and f"'{extra}'" in what["message"], (label, what)


def test_the_check_itself() -> None:
    require("plot", "figures")  # installed in the test environment: nothing happens
    exc = MissingExtraError("sweep", "a sweep", "zarr")
    assert isinstance(exc, tr.TyreRingError) and isinstance(exc, ModuleNotFoundError)
    assert str(exc) == (
        "a sweep needs the optional extra 'sweep' (xarray, zarr, tqdm), and zarr is missing: "
        "pip install 'tyre-ring[sweep]'"
    )
    again = pickle.loads(pickle.dumps(exc))
    assert str(again) == str(exc) and again.name == "zarr"
    broken = MissingExtraError("plot", "figures", "matplotlib", "numpy.core.multiarray failed to import")
    assert "matplotlib cannot be imported (numpy.core.multiarray failed to import)" in str(broken)
