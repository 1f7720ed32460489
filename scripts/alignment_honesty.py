#!/usr/bin/env python3
"""Issue 20's alignment stress test: seeded paper cells x 3 stations, counting how runs end
(converged = verified within tolerance, stopped, failed), how many are truly within the
tolerances, and the insertion rate, for the default cell, 1 px pixel noise and 5x the
hand-eye error, with and without corrections from the touch-off.

    python scripts/alignment_honesty.py [--cells 100]
"""

from __future__ import annotations

import argparse

from rotcal.alignment import AlignmentCell

TOL_MM, TOL_DEG = 0.03, 0.03


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=100)
    args = parser.parse_args()
    defaults = {"hand_eye_translation_error": 0.02e-3, "hand_eye_rotation_error": 0.00017453292519943296}
    settings = {
        "default": {},
        "1 px noise": {"pixel_noise": 1.0},
        "5x hand-eye error": {k: 5 * v for k, v in defaults.items()},
    }
    for name, cell_kwargs in settings.items():
        for corrections in (0, 3):
            counts = {"converged": 0, "stopped": 0, "failed": 0}
            within = inserted = converged_outside = 0
            for c in range(args.cells):
                cell = AlignmentCell.paper(seed=c, **cell_kwargs)
                for st in range(3):
                    run = cell.align(st, seed=1000 * c + st, max_verified_corrections=corrections)
                    counts[run.status] += 1
                    ok = run.last["distance_mm"] <= TOL_MM and run.last["angle_deg"] <= TOL_DEG
                    within += ok
                    converged_outside += run.converged and not ok
                    inserted += bool(run.insertion and run.insertion["inserted"])
            total = 3 * args.cells
            print(
                f"{name:18s} corrections {corrections}: {counts['converged']:3d} converged, {counts['stopped']:3d} "
                f"stopped, {counts['failed']:3d} failed of {total}; {within:3d} truly within tolerance; "
                f"{converged_outside} converged but outside; insertion {100 * inserted / total:.0f} %"
            )


if __name__ == "__main__":
    main()
