"""docs/api.md: its examples run (every ```python block, in order, in one namespace), and the
public names of ``runsim`` are importable without loading anything at ``import runsim``."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("runsim._core")

DOC = Path(__file__).resolve().parents[2] / "docs" / "api.md"


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_api_examples_run(capsys):
    blocks = _blocks()
    assert len(blocks) == 5  # planner, QP, WBC, the stand job's C++ loop, closed loop
    namespace: dict = {"__name__": "api_md"}
    for i, code in enumerate(blocks):
        exec(compile(code, f"{DOC.name}[block {i + 1}]", "exec"), namespace)
    said = capsys.readouterr().out
    assert "t = 3 s: CoM x" in said and "x = [0.25 1.75]" in said and "torques" in said and "completed" in said
    assert "completed max CoM xy error" in said


def test_import_runsim_is_cheap_and_exports_the_public_names():
    code = ("import sys, runsim; loaded = sorted(m for m in sys.modules if m.startswith(('runsim.', 'mujoco', 'matplotlib')));"
            "print(loaded); missing = [n for n in runsim.__all__ if not hasattr(runsim, n)]; print(missing)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    loaded, missing = res.stdout.strip().splitlines()
    assert loaded == "[]"  # nothing imported at `import runsim` ...
    assert missing == "[]"  # ... and every public name resolves on use
    import runsim

    for name in runsim.__all__:
        assert name in DOC.read_text() or name == "__version__", f"{name} is exported but not in docs/api.md"
