"""The README's Python examples run as written and say what they claim."""

import re
from pathlib import Path

import numpy as np

README = Path(__file__).resolve().parents[1] / "README.md"


def test_smoke_readme_python_examples(capsys):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert len(blocks) >= 2
    ns: dict = {}
    for code in blocks:  # one namespace: later blocks use the imports of earlier ones
        exec(compile(code, str(README), "exec"), ns)
    assert (ns["state"], ns["event"]) == (0, "created")
    assert ns["clusters"].n_classes == 10
    y, labels = ns["y"], ns["labels"]
    purity = sum(np.bincount(y[labels == c]).max() for c in np.unique(labels)) / len(y)
    assert purity > 0.6  # "purity about 0.66"
    accuracy = float(capsys.readouterr().out.split()[-1])
    assert accuracy > 0.8  # "about 0.84"
