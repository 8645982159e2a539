"""A sweep's cluster prints nothing of its own: no Dask INFO chatter, no dashboard port warning."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

SCRIPT = """
import logging
from experiments.study import runner
if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO)  # as an imported library may do (absl does)
    c = runner.make_client(workers=1)
    assert c.submit(sum, [1, 2]).result() == 3
    runner.close_client(c)
    print("done")
"""


def test_local_cluster_start_and_close_are_quiet(tmp_path):
    script = tmp_path / "quiet.py"
    script.write_text(SCRIPT)
    p = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True, timeout=120,
                       env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "done"
    assert "distributed" not in p.stderr and "8787" not in p.stderr, p.stderr
