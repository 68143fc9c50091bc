"""The code in docs/plan.md runs as written (in a temporary folder)."""

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[1] / "docs" / "plan.md"


def test_plan_doc_examples_run(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) == 4
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(DOC), "exec"), namespace)
    assert abs(namespace["found"].above.s - 1.488061302) < 1e-8
    assert namespace["box"].verdict.value == "impossible"
    assert sorted(p.name for p in (tmp_path / "docs" / "images").iterdir()) == [
        "block_in_palm.png",
        "block_in_palm_scene.png",
        "peg_in_hole.png",
        "peg_in_hole_scene.png",
    ]
