"""The committed stubs of the C++ extension (python/runsim/_core/*.pyi) match the extension that
Python imports: regenerated with pybind11-stubgen (the 'test' extra), they are identical. After a
change to bindings/: rebuild, then scripts/stubs.sh."""

import filecmp
import os
import subprocess
import sys
from pathlib import Path

import runsim

ROOT = Path(__file__).resolve().parents[2]
COMMITTED = ROOT / "python" / "runsim" / "_core"


def test_core_stubs_are_current(tmp_path: Path) -> None:
    env = dict(os.environ, PYTHON=sys.executable,
               PYTHONPATH=os.pathsep.join([str(Path(runsim.__file__).resolve().parents[1]),
                                           os.environ.get("PYTHONPATH", "")]))
    res = subprocess.run(["bash", str(ROOT / "scripts" / "stubs.sh"), str(tmp_path)], env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    fresh = tmp_path / "runsim" / "_core"
    names = sorted(p.name for p in fresh.glob("*.pyi"))
    assert "__init__.pyi" in names and "planner.pyi" in names, names
    committed = sorted(p.name for p in COMMITTED.glob("*.pyi"))
    assert committed == names, f"stub files differ: committed {committed}, generated {names}; run scripts/stubs.sh"
    stale = [n for n in names if not filecmp.cmp(fresh / n, COMMITTED / n, shallow=False)]
    assert not stale, f"stale stubs {stale}: run scripts/stubs.sh after rebuilding the extension"
    # the typed planner output is in the stubs, named
    text = (COMMITTED / "planner.pyi").read_text()
    for name in ("class PlannerOutput", "def footstep_target(self)", "def fields()"):
        assert name in text, name
