#!/usr/bin/env python3
"""Check of plot_speed_accuracy.crossings on curves whose crossing is known exactly: two power laws,
error = 1/cost (fixed) and error = 1e3/cost² (CVODE), cross at cost 1e3, error 1e-3; both are straight
in log-log, so the linear interpolation between bracketing points is exact (to round-off, 1e-12)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_speed_accuracy import crossings  # noqa: E402


def main():
    fixed = [(x, -x) for x in (0.0, 1.0, 2.0, 3.3, 4.0, 5.0)]  # log10 cost, log10 error
    cvode = [(x, 3.0 - 2.0 * x) for x in (1.5, 2.5, 3.5, 4.5)]
    found, everywhere = crossings(fixed, cvode)
    assert everywhere is None and len(found) == 1, (found, everywhere)
    x, y, below = found[0]
    assert abs(x - 3.0) < 1e-12 and abs(y + 3.0) < 1e-12, (x, y)
    assert below, "the fixed step has the smaller error below the crossing cost"
    found, everywhere = crossings(fixed, [(x, y + 10) for x, y in cvode])  # never crosses: fixed better
    assert found == [] and everywhere is True, (found, everywhere)
    assert crossings(fixed, [(x + 10, y) for x, y in cvode]) == (None, None)  # no common cost range
    print("crossings: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
