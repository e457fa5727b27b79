"""The README's Python example runs as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has no Python example"
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    assert (tmp_path / "out" / "pattern.fold").exists()
    gain, drift, defect, worst = (float(v) for v in capsys.readouterr().out.split())
    assert gain >= 3.0 and drift <= 0.03
    assert defect <= 1e-10 and worst <= 0.03
