"""docs/python.md's complete example runs as written, on the CLI's sample stone tool."""
import re

import pytest

from conftest import ROOT, run_cli


def test_the_example_in_docs_python_md_runs(tmp_path, cli, monkeypatch):
    pytest.importorskip("matplotlib")
    pytest.importorskip("open3d")
    import matplotlib

    matplotlib.use("Agg")
    text = (ROOT / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    run_cli(cli, "sample", "stone", "-n", "60000", "-o", tmp_path / "stone.ply")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(blocks[0], "docs/python.md", "exec"), namespace)
    assert (tmp_path / "lines.png").stat().st_size > 0
    assert (tmp_path / "illustration.svg").read_text().rstrip().endswith("</svg>")
    assert len(namespace["lineset"].lines) > 0
    # the two-liner both ways
    np = namespace["np"]
    before = np.asarray(namespace["pcd"].points).copy()
    exec(compile(blocks[1], "docs/python.md", "exec"), namespace)
    assert np.array_equal(np.asarray(namespace["pcd"].points), before)  # there and back, every bit
