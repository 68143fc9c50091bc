"""Tolerances are bounded to safe ranges, so none can certify a matrix that has a witness.

The reproduction: the peg-in-hole at φ = 0.3 has the jamming matrix [-2.338, 1.103]
(c = (0, 1) gives +1.10, jamming possible). With ``certificate_residual = 0.5`` and
``witness_margin = 0.9`` it used to come out ``impossible (proof verified)``, exit 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jampin import InputError, Tolerances, Verdict
from jampin.cli.exit_codes import EXIT_POSSIBLE
from jampin.cli.main import main
from jampin.decision.certificate import decide
from jampin.files.scene_file import bundled_files, load
from jampin.tolerances import MARGIN_FACTOR, SAFE_RANGES

PEG = bundled_files()["peg_in_hole"]
LOOSE = "\n[analysis.tolerances]\ncertificate_residual = 0.5\nwitness_margin = 0.9\n"


def peg_file(tmp_path: Path, tolerances: str) -> Path:
    path = tmp_path / "peg_in_hole.toml"
    text = PEG.read_text().replace('[analysis]\nplane = "xy"\n', '[analysis]\nplane = "xy"\n' + tolerances)
    assert tolerances in text
    path.write_text(text)
    return path


def test_loose_tolerances_are_refused_in_python():
    with pytest.raises(InputError, match=r"Tolerances\.certificate_residual: 0\.5 is outside its safe range"):
        Tolerances(certificate_residual=0.5, witness_margin=0.9)
    with pytest.raises(InputError, match=r"Tolerances\.witness_margin: 0\.9 is outside its safe range"):
        Tolerances(witness_margin=0.9)


def test_loose_tolerances_are_refused_by_the_cli_with_exit_2(tmp_path, capsys):
    code = main(["analyze", str(peg_file(tmp_path, LOOSE)), "--set", "phi=0.3"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert "Tolerances.witness_margin" in err or "Tolerances.certificate_residual" in err
    assert "Traceback" not in err


def test_the_peg_at_0_3_is_possible_with_any_accepted_tolerances(tmp_path):
    """With the largest accepted residual (and the hardest witness margin), the matrix stays possible."""
    loosest = Tolerances(
        singular_condition=SAFE_RANGES["singular_condition"][1], slip=SAFE_RANGES["slip"][0],
        cone=SAFE_RANGES["cone"][0], zero_row=SAFE_RANGES["zero_row"][0],
        witness_margin=SAFE_RANGES["witness_margin"][1],
        certificate_residual=SAFE_RANGES["certificate_residual"][1],
    )
    assert loosest.certificate_residual * MARGIN_FACTOR <= loosest.witness_margin
    scene = load(peg_file(tmp_path, ""))
    matrix = scene.analyze({"phi": 0.3}).jamming_matrix
    assert np.allclose(matrix.values, [[-2.338, 1.103]], atol=1e-3)
    for tolerances in (loosest, Tolerances()):
        assert decide(matrix.normalized, matrix.n_y, tolerances).verdict is Verdict.POSSIBLE


@pytest.mark.parametrize("name", sorted(SAFE_RANGES))
def test_every_tolerance_has_a_safe_range(name):
    low, high = SAFE_RANGES[name]
    default = getattr(Tolerances(), name)
    assert low <= default <= high
    for outside in (low / 10, high * 10):
        if outside > 0:
            with pytest.raises(InputError, match=rf"Tolerances\.{name}: .* outside its safe range"):
                Tolerances(**{name: outside})


def test_residual_and_witness_margin_keep_their_margin_factor():
    Tolerances(certificate_residual=1e-11, witness_margin=1e-8)
    with pytest.raises(InputError, match=r"certificate_residual: must be at most witness_margin / 1000"):
        Tolerances(certificate_residual=1e-10, witness_margin=1e-8)


def test_booleans_are_not_tolerances():
    with pytest.raises(InputError, match=r"Tolerances\.cone: must be a finite positive number, got True"):
        Tolerances(cone=True)


def test_non_default_tolerances_are_printed(tmp_path, capsys):
    changed = "\n[analysis.tolerances]\ncertificate_residual = 1e-13\nzero_row = 1e-10\n"
    path = peg_file(tmp_path, changed)
    result = load(path).analyze({"phi": 0.3})
    assert result.tolerances.changed() == {"zero_row": 1e-10, "certificate_residual": 1e-13}
    assert "non-default tolerances: zero_row=1e-10, certificate_residual=1e-13" in result.explain()
    assert main(["analyze", str(path), "--set", "phi=0.3"]) == EXIT_POSSIBLE
    assert "tolerances  zero_row=1e-10, certificate_residual=1e-13" in capsys.readouterr().out
    assert "non-default" not in load(peg_file(tmp_path, "")).analyze({"phi": 0.3}).explain()
    assert main(["analyze", str(peg_file(tmp_path, "")), "--set", "phi=0.3"]) == EXIT_POSSIBLE
    assert "tolerances " not in capsys.readouterr().out
