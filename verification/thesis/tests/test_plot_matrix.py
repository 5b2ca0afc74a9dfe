"""plot_matrix.case5_cells: the Case 5 ratio per cell over its replicas, against hand-worked values."""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
import plot_matrix  # noqa: E402


def test_geometric_mean_interval_and_p_by_hand():
    # Ratios 2 and 8: ln r = ln 2, ln 8 → mean ln 4 (geometric mean 4), sd = (ln 8 − ln 2)/√2 = ln 4/√2,
    # se = ln 4/2, t = 2 on 1 dof. Student's t with 1 dof is Cauchy: t(0.975, 1) = tan(0.475 π) = 12.7062…,
    # two-sided p = 1 − 2·atan(2)/π = 0.29517.
    runs = [(0.0108, 0.5, 1, 0.08, 0.04, 2.0), (0.0108, 0.5, 2, 0.16, 0.02, 8.0),
            (0.0112, 1.0, 1, 0.1, 0.1, 1.0), (0.0112, 1.0, 2, 0.1, 0.1, 1.0)]
    cells = plot_matrix.case5_cells(runs)
    assert [(c["S2"], c["alpha"], c["n"]) for c in cells] == [(0.0108, 0.5, 2), (0.0112, 1.0, 2)]
    c = cells[0]
    tq = math.tan(0.475 * math.pi)
    assert math.isclose(c["gmean"], 4.0, rel_tol=1e-12)
    assert math.isclose(c["lo"], math.exp(math.log(4) * (1 - tq / 2)), rel_tol=1e-9)
    assert math.isclose(c["hi"], math.exp(math.log(4) * (1 + tq / 2)), rel_tol=1e-9)
    assert math.isclose(c["p"], 1 - 2 * math.atan(2) / math.pi, rel_tol=1e-9)
    assert math.isclose(c["measured"], 0.12) and math.isclose(c["predicted"], 0.03)
    # Equal ratios of exactly 1: no spread, no difference from the theory.
    assert cells[1]["gmean"] == 1.0 and cells[1]["p"] == 1.0
