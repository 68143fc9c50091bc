"""plan_report: boundaries and critical friction as 80-column text."""

import math
import re

from jampin.plan.report import plan_report
from jampin.scenes import block_in_palm, peg_in_hole


def test_block_report_names_the_boundary_and_fits_80_columns():
    text = plan_report(block_in_palm(), configurations=[0.3])
    assert all(len(line) <= 80 for line in text.splitlines())
    assert "s = 0.75 +- " in text and "impossible -> not-stable (condition 3)" in text
    # critical scale at x = 0.3 is where the paper's Q_I (eq. 15) is singular: k = 1.488061302
    assert re.search(r"up: k = 1\.4880613\d*: impossible -> not-stable", text)


def test_peg_report_joins_the_undetermined_band():
    phi = 0.1
    text = plan_report(peg_in_hole(), configurations=[phi])
    expected = (math.cos(phi) - 0.95) / math.sin(phi) / 0.3  # wedging line, mu_wall = 0.3
    found = re.search(r"up: k = ([0-9.]+): impossible -> possible \(through an", text)
    assert found and abs(float(found.group(1)) - expected) < 1e-7
    assert all(len(line) <= 80 for line in text.splitlines())
